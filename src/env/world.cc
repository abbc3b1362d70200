#include "env/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/check.h"

namespace forage {

World::World(const WorldConfig& config)
    : config_(config),
      grid_(static_cast<size_t>(config.env.size) * config.env.size, 0),
      pos_(1 + config.env.allies + config.env.adversaries),
      active_(pos_.size(), 1),
      move_order_(config.env.move_order == "sequential" ? MoveOrder::kSequential
                  : config.env.move_order == "shuffled" ? MoveOrder::kShuffled
                                                        : MoveOrder::kSimultaneous),
      shaping_every_step_(config.reward.shaping == "every_step"),
      limits_team_only_(config.env.limits_apply_to == "team") {
  SetActiveAllies(config.env.allies);
}

Role World::role(AgentId id) const {
  if (id == 0) return Role::kLeader;
  if (id < first_adversary()) return Role::kAlly;
  return Role::kAdversary;
}

void World::SetActiveAllies(int active_allies) {
  FORAGE_CHECK_LE(active_allies, num_allies());
  team_.clear();
  for (AgentId id = 0; id < num_agents(); ++id) {
    active_[id] = role(id) != Role::kAlly || id <= active_allies;
    if (active_[id] && IsTeam(role(id))) team_.push_back(id);
  }
}

void World::SetResource(Pos p, bool present) {
  auto& cell = grid_[Index(p)];
  resources_left_ += static_cast<int>(present) - static_cast<int>(cell);
  cell = present;
}

void World::ClearResources() {
  std::fill(grid_.begin(), grid_.end(), 0);
  resources_left_ = 0;
}

Pos World::Clamp(Pos p) const {
  return {std::clamp(p.x, 0, size() - 1), std::clamp(p.y, 0, size() - 1)};
}

void World::Reset(int active_allies, bool leader_at_centre, Stream& spawn, Stream& resources) {
  SetActiveAllies(active_allies);
  const double sigma = config_.env.ResolvedSpawnSigma();
  const Pos c = centre();
  for (AgentId id = 0; id < num_agents(); ++id) {
    if (!active(id)) continue;
    if (id == 0 && leader_at_centre) {
      pos_[id] = c;
      continue;
    }
    // Both coordinates are always drawn, in this order, so the stream's use is fixed.
    const double x = c.x + sigma * spawn.Normal();
    const double y = c.y + sigma * spawn.Normal();
    pos_[id] = Clamp({static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))});
  }
  std::fill(grid_.begin(), grid_.end(), 0);
  // One draw per cell, occupied or not, so that resources do not depend on the spawn.
  const double density = config_.env.density;
  resources_left_ = 0;
  for (std::uint8_t& cell : grid_) {
    cell = resources.Bernoulli(density);
    resources_left_ += cell;
  }
  for (AgentId id = 0; id < num_agents(); ++id) {
    if (active(id)) SetResource(pos_[id], false);
  }
}

int World::Nearest(AgentId id, bool adversaries) const {
  int best = -1;
  for (AgentId other = 0; other < num_agents(); ++other) {
    if (other == id || !active(other) || (role(other) == Role::kAdversary) != adversaries) continue;
    const int d = Manhattan(pos_[id], pos_[other]);
    if (best < 0 || d < best) best = d;
  }
  return best;
}

void World::Proximity(AgentId id, double& re, double& ra) const {
  const double d_max = config_.env.max_distance();
  re = 0;
  ra = 0;
  const Pos me = pos_[id];
  for (AgentId other = 0; other < num_agents(); ++other) {
    if (other == id || !active(other)) continue;
    const double d = Manhattan(me, pos_[other]) / d_max;
    if (role(other) == Role::kAdversary) {
      re += 1.0 - d;
    } else {
      ra += d;
    }
  }
}

StepOutcome World::CollectReward(AgentId id) const {
  const double rc = config_.reward.collect;
  double re, ra;
  Proximity(id, re, ra);
  StepOutcome o;
  o.collected = true;
  o.r_c = rc;
  o.r_e = rc * config_.reward.w_adversary * re;
  o.r_a = rc * config_.reward.w_ally * ra;
  return o;
}

void World::Move(AgentId id, Action action) {
  const Pos d = Offset(action);
  const Pos next{pos_[id].x + d.x, pos_[id].y + d.y};
  if (InBounds(next)) pos_[id] = next;  // hard borders: off the grid means stay
}

void World::Collect(AgentId winner, std::span<StepOutcome> out) {
  SetResource(pos_[winner], false);
  if (!IsTeam(role(winner))) {
    out[winner].collected = true;
  } else if (shaping_every_step_) {
    out[winner].collected = true;
    out[winner].r_c = config_.reward.collect;
  } else {
    out[winner] = CollectReward(winner);
  }
}

void World::AddStepShaping(std::span<StepOutcome> out) const {
  for (AgentId id : team_) {
    double re, ra;
    Proximity(id, re, ra);
    out[id].r_e = config_.reward.w_adversary * re;
    out[id].r_a = config_.reward.w_ally * ra;
  }
}

void World::Reset(int active_allies, bool leader_at_centre, WorldStreams& streams) {
  Reset(active_allies, leader_at_centre, streams.spawn, streams.resources);
  if (config_.env.sensor_noise > 0) sensor_key_ = streams.sensor.Next();
}

bool World::Misread(AgentId id, Pos p) const {
  const std::uint64_t h =
      Mix64(sensor_key_ ^ Mix64((static_cast<std::uint64_t>(id) << 32) ^ Index(p)));
  return static_cast<double>(h >> 11) * 0x1.0p-53 < config_.env.sensor_noise;
}

void World::Step(std::span<const Action> actions, Stream& contest, std::span<StepOutcome> out) {
  FORAGE_CHECK(config_.env.sensor_noise == 0 && config_.env.actuator_failure == 0);
  StepMoves(actions, nullptr, contest, out);
}

void World::Step(std::span<const Action> actions, WorldStreams& streams,
                 std::span<StepOutcome> out) {
  const std::uint8_t* stays = nullptr;
  if (config_.env.actuator_failure > 0) {
    stays_.assign(pos_.size(), 0);
    for (AgentId id = 0; id < num_agents(); ++id) {
      if (active(id) && limited(id)) {
        stays_[id] = streams.actuator.Uniform() < config_.env.actuator_failure;
      }
    }
    stays = stays_.data();
  }
  StepMoves(actions, stays, streams.contest, out);
  if (config_.env.sensor_noise > 0) sensor_key_ = streams.sensor.Next();
}

void World::StepMoves(std::span<const Action> actions, const std::uint8_t* stays, Stream& contest,
                      std::span<StepOutcome> out) {
  FORAGE_CHECK_EQ(actions.size(), pos_.size());
  FORAGE_CHECK_EQ(out.size(), pos_.size());
  for (AgentId id = 0; id < num_agents(); ++id) out[id] = StepOutcome{};
  if (move_order_ == MoveOrder::kSimultaneous) {
    for (AgentId id = 0; id < num_agents(); ++id) {
      if (active(id) && !(stays && stays[id])) Move(id, actions[id]);
    }
    // Collection. An agent is a contender for its cell's resource; the first contender
    // of a cell (in id order) resolves the whole cell, so each cell is decided once.
    for (AgentId id = 0; id < num_agents(); ++id) {
      if (!active(id) || !resource(pos_[id])) continue;
      contenders_.clear();
      for (AgentId other = id; other < num_agents(); ++other) {
        if (active(other) && pos_[other] == pos_[id]) contenders_.push_back(other);
      }
      Collect(contenders_.size() == 1 ? id : contenders_[contest.Below(contenders_.size())], out);
    }
  } else {
    order_.clear();
    for (AgentId id = 0; id < num_agents(); ++id) {
      if (active(id)) order_.push_back(id);
    }
    if (move_order_ == MoveOrder::kShuffled) {  // Fisher-Yates, from the contest stream
      for (size_t i = order_.size(); i > 1; --i) std::swap(order_[i - 1], order_[contest.Below(i)]);
    }
    for (AgentId id : order_) {
      if (!(stays && stays[id])) Move(id, actions[id]);
      if (resource(pos_[id])) Collect(id, out);
    }
  }
  if (shaping_every_step_) AddStepShaping(out);
}

void World::Observe(AgentId id, float* out) const {
  const int r = config_.env.radius;
  const int w = config_.env.window();
  const int plane = w * w;
  std::memset(out, 0, sizeof(float) * kObsChannels * plane);
  const Pos me = pos_[id];
  // Resources: copy the visible part of each grid row.
  const int y0 = std::max(0, me.y - r), y1 = std::min(size() - 1, me.y + r);
  const int x0 = std::max(0, me.x - r), x1 = std::min(size() - 1, me.x + r);
  const bool noisy = noisy_sensors(id);
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = &grid_[Index({0, y})];
    // dst points at window column x0 - me.x + r >= 0, inside out (not before it).
    float* dst = out + (y - me.y + r) * w + (x0 - me.x + r);
    if (noisy) {
      for (int x = x0; x <= x1; ++x) dst[x - x0] = PerceivedResource(id, {x, y});
    } else {
      for (int x = x0; x <= x1; ++x) dst[x - x0] = row[x];
    }
  }
  for (AgentId other = 0; other < num_agents(); ++other) {
    if (other == id || !active(other)) continue;
    const int wx = pos_[other].x - me.x + r, wy = pos_[other].y - me.y + r;
    if (wx < 0 || wy < 0 || wx >= w || wy >= w) continue;
    const int channel = role(other) == Role::kAdversary ? 2 : 1;
    out[channel * plane + wy * w + wx] = 1.0f;
  }
}

}  // namespace forage
