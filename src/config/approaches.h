// Every approach forage knows, one row each: its name (run.approach), what the figures
// call it, how its networks are laid out (which decides its model files and how the cost
// model counts its work), and whether the paper has it. Torch-free: the loader, the docs,
// `forage schema --json` (and through it the analysis package) and the cost model read
// it. Adding an approach takes its header in src/learn/, one row here and one line in
// learn/factory.cc (docs/adding-an-approach.md); the approaches tests fail until all
// three are there.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace forage {

// How an approach's networks are laid out.
enum class NetworkLayout {
  kLeaderAndCopies,  // one network learns (the leader's); allies act on mutated copies
  kOnePerAgent,      // every team agent learns its own network
  kCentral,          // one network sees every team agent's window and moves them all
  kShared,           // one network every team agent acts on and trains on all transitions
};

struct ApproachRow {
  std::string_view name;         // run.approach
  std::string_view label;        // the figures' label ("\n" breaks it)
  std::string_view short_label;  // tables and legends
  std::string_view colour;       // Okabe-Ito (distinct in colour-blind vision)
  std::string_view marker;       // matplotlib's marker: apart in grey too
  std::string_view hatch;        // matplotlib's hatch, for bars
  NetworkLayout layout;
  bool in_paper;
};

inline constexpr std::array kApproachRows = {
    ApproachRow{"sharing", "single-agent learning\n(model sharing)", "sharing", "#0072B2", "o",
                "////", NetworkLayout::kLeaderAndCopies, true},
    ApproachRow{"marl", "MARL", "MARL", "#E69F00", "s", "....", NetworkLayout::kOnePerAgent, true},
    ApproachRow{"centralised", "centralised DQN", "centralised", "#009E73", "D", "xxxx",
                NetworkLayout::kCentral, true},
    ApproachRow{"shared-dqn", "parameter sharing\n(shared DQN)", "shared-dqn", "#CC79A7", "^",
                "\\\\\\\\", NetworkLayout::kShared, false},
};

// run.approach's choices: the rows' names, in order (checked below at compile time).
inline constexpr std::string_view kApproaches = "sharing|marl|centralised|shared-dqn";

constexpr bool ApproachesListTheRows() {
  std::string_view rest = kApproaches;
  for (const ApproachRow& row : kApproachRows) {
    const size_t bar = rest.find('|');
    if (rest.substr(0, bar) != row.name) return false;
    rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
  }
  return rest.empty();
}
static_assert(ApproachesListTheRows(), "kApproaches must list kApproachRows' names, in order");

// The row of NAME, or nullptr.
constexpr const ApproachRow* FindApproachRow(std::string_view name) {
  for (const ApproachRow& row : kApproachRows) {
    if (row.name == name) return &row;
  }
  return nullptr;
}

// The model files of run.save_models, one per network that acts in evaluation; their
// names are made here only (LibTorch's serialisation of the module).
namespace model_files {
inline constexpr std::string_view kSuffix = ".pt";
inline std::string Leader() { return "leader.pt"; }
inline std::string Ally(int k) { return "ally-" + std::to_string(k) + ".pt"; }    // 1..allies
inline std::string Agent(int i) { return "agent-" + std::to_string(i) + ".pt"; }  // 0..allies
inline std::string Central() { return "central.pt"; }
inline std::string Shared() { return "shared.pt"; }
}  // namespace model_files

// The model files a run of LAYOUT with ALLIES allies saves, in the order it writes them.
inline std::vector<std::string> ModelFileNames(NetworkLayout layout, int allies) {
  std::vector<std::string> out;
  switch (layout) {
    case NetworkLayout::kLeaderAndCopies:
      out.push_back(model_files::Leader());
      for (int k = 1; k <= allies; ++k) out.push_back(model_files::Ally(k));
      break;
    case NetworkLayout::kOnePerAgent:
      for (int i = 0; i <= allies; ++i) out.push_back(model_files::Agent(i));
      break;
    case NetworkLayout::kCentral:
      out.push_back(model_files::Central());
      break;
    case NetworkLayout::kShared:
      out.push_back(model_files::Shared());
      break;
  }
  return out;
}

}  // namespace forage
