// The foraging world: a square grid of resources, a team (one leader, some allies) and
// greedy adversaries. The World is a copyable value; it owns no randomness: every
// function that draws takes the Stream it draws from.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/random.h"
#include "core/types.h"
#include "env/world_config.h"

namespace forage {

// What one agent got from one step. The three reward parts stay apart everywhere:
// the paper's Fig. 3 is built from them.
struct StepOutcome {
  bool collected = false;
  double r_c = 0;  // Rc
  double r_e = 0;  // Rc * we * sum over adversaries (1 - d/D)
  double r_a = 0;  // Rc * wa * sum over the other team agents (d/D)
  double reward() const { return r_c + r_e + r_a; }
};

// Observation layout: channels x window x window floats, row-major, channel first.
inline constexpr int kObsChannels = 3;  // resources, allies (other team agents), adversaries

// The streams the world's own randomness draws from, one per purpose. `phase` separates
// training from evaluation, so that every approach and every split of a seed meets the
// same evaluation worlds.
struct WorldStreams {
  WorldStreams(std::uint64_t seed, std::string_view phase)
      : spawn(seed, std::string(phase) + "/spawn"),
        resources(seed, std::string(phase) + "/resources"),
        contest(seed, std::string(phase) + "/contest"),
        adversaries(seed, std::string(phase) + "/adversaries"),
        sensor(seed, std::string(phase) + "/sensor"),
        actuator(seed, std::string(phase) + "/actuator") {}
  Stream spawn, resources, contest, adversaries;
  // env.sensor_noise and env.actuator_failure: drawn only when they are above 0, so a
  // world without them draws what it drew before they existed.
  Stream sensor, actuator;
};

class World {
 public:
  // `config` must be validated (the suite loader does it).
  explicit World(const WorldConfig& config);

  const WorldConfig& config() const { return config_; }
  int size() const { return config_.env.size; }
  Pos centre() const { return {size() / 2, size() / 2}; }

  // Agents: id 0 the leader, 1..allies the allies, then the adversaries.
  int num_agents() const { return static_cast<int>(pos_.size()); }
  int num_allies() const { return config_.env.allies; }
  AgentId first_adversary() const { return 1 + config_.env.allies; }
  Role role(AgentId id) const;
  // An ally is active only once it has a model (from lifetime 2 in model sharing).
  bool active(AgentId id) const { return active_[id] != 0; }
  Pos position(AgentId id) const { return pos_[id]; }
  // Active team agents in id order.
  const std::vector<AgentId>& team() const { return team_; }

  // Starts an episode: `active_allies` of the allies take part; every active agent spawns
  // from the centred normal (the leader at the exact centre when leader_at_centre), then
  // each cell no agent stands on holds a resource with probability density.
  void Reset(int active_allies, bool leader_at_centre, Stream& spawn, Stream& resources);
  // The same from the world's streams, and the sensor noise of the first observations.
  void Reset(int active_allies, bool leader_at_centre, WorldStreams& streams);

  // One step: actions[id] for every agent id (inactive ones ignored), all chosen from the
  // same pre-step state. env.move_order simultaneous: moves are applied, then every cell
  // holding a resource and at least one agent is collected by one of them, at random
  // when several; sequential / shuffled: each agent moves and collects in turn (id order
  // / an order drawn from `contest`). out[id] receives each agent's outcome.
  // Without the robots' limits (env.sensor_noise and env.actuator_failure 0) only.
  void Step(std::span<const Action> actions, Stream& contest, std::span<StepOutcome> out);
  // The same with the limits: each affected agent's move fails (it stays) with
  // env.actuator_failure, one actuator draw per affected active agent in id order; then
  // the next observations' sensor noise is drawn.
  void Step(std::span<const Action> actions, WorldStreams& streams, std::span<StepOutcome> out);

  // Writes the observation of `id` (kObsChannels x window x window) into out.
  void Observe(AgentId id, float* out) const;
  int observation_size() const {
    return kObsChannels * config_.env.window() * config_.env.window();
  }

  bool resource(Pos p) const { return grid_[Index(p)] != 0; }
  // Whether `id` sees a resource at p (in bounds) this step: resource(p), misread with
  // env.sensor_noise when its limits apply to `id`.
  bool PerceivedResource(AgentId id, Pos p) const {
    return noisy_sensors(id) ? resource(p) != Misread(id, p) : resource(p);
  }
  int resources_left() const { return resources_left_; }
  bool InBounds(Pos p) const { return p.x >= 0 && p.y >= 0 && p.x < size() && p.y < size(); }

  // Reward parts for `id` collecting with the present positions (used by Step; public so
  // that tests and role metrics can compute them for hand-built placements).
  StepOutcome CollectReward(AgentId id) const;

  // Manhattan distance from `id` to the nearest active adversary / other team agent, or
  // -1 when there is none (role metrics: where an agent collects).
  int NearestAdversary(AgentId id) const { return Nearest(id, /*adversaries=*/true); }
  int NearestTeammate(AgentId id) const { return Nearest(id, /*adversaries=*/false); }

  // For tests and hand-built scenarios: place agents and resources directly.
  void SetPosition(AgentId id, Pos p) { pos_[id] = p; }
  void SetActiveAllies(int active_allies);
  void SetResource(Pos p, bool present);
  void ClearResources();

 private:
  enum class MoveOrder { kSimultaneous, kSequential, kShuffled };

  int Index(Pos p) const { return p.y * size() + p.x; }
  bool limited(AgentId id) const { return !limits_team_only_ || role(id) != Role::kAdversary; }
  bool noisy_sensors(AgentId id) const { return config_.env.sensor_noise > 0 && limited(id); }
  // This step's misreading of p by id: a hash of the step's sensor key, id and p (so that
  // the team's observations and the adversaries' choices see one noisy view per step).
  bool Misread(AgentId id, Pos p) const;
  void StepMoves(std::span<const Action> actions, const std::uint8_t* stays, Stream& contest,
                 std::span<StepOutcome> out);
  void Move(AgentId id, Action action);
  void Collect(AgentId winner, std::span<StepOutcome> out);
  // reward.shaping every_step: the team's we Re + wa Ra of this step's positions.
  void AddStepShaping(std::span<StepOutcome> out) const;
  // Re and Ra before their weights: sums over the other active agents of 1 - d/D
  // (adversaries) and d/D (team agents), D the largest Manhattan distance.
  void Proximity(AgentId id, double& re, double& ra) const;
  int Nearest(AgentId id, bool adversaries) const;
  Pos Clamp(Pos p) const;

  WorldConfig config_;
  std::vector<std::uint8_t> grid_;  // 1 where a resource lies
  int resources_left_ = 0;
  std::vector<Pos> pos_;
  std::vector<std::uint8_t> active_;
  std::vector<AgentId> team_;
  std::vector<AgentId> contenders_;  // scratch for Step
  std::vector<AgentId> order_;       // scratch for Step
  MoveOrder move_order_;
  bool shaping_every_step_;
  bool limits_team_only_;
  std::uint64_t sensor_key_ = 0;
  std::vector<std::uint8_t> stays_;  // scratch for Step: 1 where a move failed
};

}  // namespace forage
