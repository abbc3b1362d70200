// Scripted policies: the greedy forager (the adversaries' policy, also available to the
// team) and the uniform random mover.
#pragma once

#include <vector>

#include "core/random.h"
#include "core/types.h"
#include "env/world.h"

namespace forage {

// Heads for the closest resource by Manhattan distance inside the agent's
// (2r+1) x (2r+1) window, ties at random; steps along the axis with the larger gap, at
// random between the two on equal gaps; with nothing visible it moves at random.
class GreedyPolicy {
 public:
  explicit GreedyPolicy(int radius);
  Action Choose(const World& world, AgentId id, Stream& stream) const;

 private:
  // Window offsets grouped by Manhattan distance 1..2r; ring_start_[d] indexes offsets_.
  std::vector<Pos> offsets_;
  std::vector<int> ring_start_;
  mutable std::vector<Pos> candidates_;  // scratch: not shared between threads
};

inline Action RandomAction(Stream& stream) {
  return static_cast<Action>(stream.Below(kNumActions));
}

}  // namespace forage
