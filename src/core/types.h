// Small value types shared by every layer: positions, moves, agent roles.
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace forage {

// A cell of the grid. x is the column, y the row, both from 0.
struct Pos {
  int x = 0;
  int y = 0;
  friend constexpr bool operator==(Pos a, Pos b) { return a.x == b.x && a.y == b.y; }
  friend constexpr bool operator!=(Pos a, Pos b) { return !(a == b); }
};

constexpr int Manhattan(Pos a, Pos b) { return std::abs(a.x - b.x) + std::abs(a.y - b.y); }

// The four orthogonal moves. The numeric values are the Q-network's output indices.
enum class Action : std::uint8_t { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };
inline constexpr int kNumActions = 4;
inline constexpr std::array<Action, kNumActions> kAllActions = {Action::kUp, Action::kDown,
                                                                Action::kLeft, Action::kRight};

// up is y-1, down y+1, left x-1, right x+1.
constexpr Pos Offset(Action a) {
  switch (a) {
    case Action::kUp: return {0, -1};
    case Action::kDown: return {0, 1};
    case Action::kLeft: return {-1, 0};
    case Action::kRight: return {1, 0};
  }
  return {0, 0};
}

constexpr std::string_view ActionName(Action a) {
  switch (a) {
    case Action::kUp: return "up";
    case Action::kDown: return "down";
    case Action::kLeft: return "left";
    case Action::kRight: return "right";
  }
  return "?";
}

// Agent ids are stable within a run: the leader is 0, allies 1..allies, adversaries after.
using AgentId = int;

enum class Role : std::uint8_t { kLeader, kAlly, kAdversary };

constexpr std::string_view RoleName(Role r) {
  switch (r) {
    case Role::kLeader: return "leader";
    case Role::kAlly: return "ally";
    case Role::kAdversary: return "adversary";
  }
  return "?";
}

constexpr bool IsTeam(Role r) { return r != Role::kAdversary; }

}  // namespace forage
