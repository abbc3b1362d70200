#include "agents/scripted.h"

#include <cstdlib>

namespace forage {

GreedyPolicy::GreedyPolicy(int radius) {
  ring_start_.assign(2 * radius + 2, 0);
  for (int d = 1; d <= 2 * radius; ++d) {
    ring_start_[d] = static_cast<int>(offsets_.size());
    // A fixed order within a ring (row, then column) keeps tie-breaking reproducible.
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        if (std::abs(dx) + std::abs(dy) == d) offsets_.push_back({dx, dy});
      }
    }
  }
  ring_start_[2 * radius + 1] = static_cast<int>(offsets_.size());
}

Action GreedyPolicy::Choose(const World& world, AgentId id, Stream& stream) const {
  const Pos me = world.position(id);
  const int rings = static_cast<int>(ring_start_.size()) - 1;
  for (int d = 1; d < rings; ++d) {
    candidates_.clear();
    for (int i = ring_start_[d]; i < ring_start_[d + 1]; ++i) {
      const Pos p{me.x + offsets_[i].x, me.y + offsets_[i].y};
      if (world.InBounds(p) && world.PerceivedResource(id, p)) candidates_.push_back(p);
    }
    if (candidates_.empty()) continue;
    const Pos target =
        candidates_.size() == 1 ? candidates_[0] : candidates_[stream.Below(candidates_.size())];
    const int dx = target.x - me.x, dy = target.y - me.y;
    bool horizontal = std::abs(dx) > std::abs(dy);
    if (std::abs(dx) == std::abs(dy)) horizontal = stream.Below(2) == 0;
    if (horizontal) return dx > 0 ? Action::kRight : Action::kLeft;
    return dy > 0 ? Action::kDown : Action::kUp;
  }
  return RandomAction(stream);
}

}  // namespace forage
