#include "learn/cost_model.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "env/world.h"

namespace forage {
namespace {
// A name no row of config/approaches.h has: every row's layout has its cost below.
std::string NoModel(const std::string& approach) {
  return "learn/cost_model.cc has no estimate for approach '" + approach + "'";
}
}  // namespace

double ForwardMacs(const Config& c, int in_channels, int heads) {
  const double w = c.world.env.window();
  const double s = (c.world.env.window() - 3) / 2 + 1;
  const NetworkParams& n = c.network;
  return w * w * n.conv1_channels * in_channels * 9 +
         s * s * n.conv2_channels * n.conv1_channels * 9 + s * s * n.conv2_channels * n.hidden +
         n.hidden * heads * 4.0;
}

EstimateRates RatesFromBench(const Config& paper, double update_s, double forward_s,
                             double env_step_s, std::string source) {
  const double single = ForwardMacs(paper, kObsChannels, 1);
  EstimateRates r;
  r.train_macs_per_s = paper.dqn.batch_size * 4.0 * single / update_s;
  r.infer_macs_per_s = single / forward_s;
  r.env_s_per_step = env_step_s;
  r.source = std::move(source);
  return r;
}

double EstimateTrainStepSeconds(const Config& c, const EstimateRates& rates) {
  const int team = 1 + c.world.env.allies;
  const double single = ForwardMacs(c, kObsChannels, 1);
  const double update = c.dqn.batch_size * 4.0 / rates.train_macs_per_s / c.dqn.update_every;
  const double infer = 1.0 / rates.infer_macs_per_s;
  double step = rates.env_s_per_step;
  const ApproachRow* row = FindApproachRow(c.run.approach);
  if (!row) throw std::invalid_argument(NoModel(c.run.approach));
  switch (row->layout) {
    case NetworkLayout::kOnePerAgent:
      step += team * single * (infer + update);
      break;
    case NetworkLayout::kCentral:
      step += ForwardMacs(c, kObsChannels * team, team) * (infer + update);
      break;
    case NetworkLayout::kShared:
      // Every agent acts on the one network; one update every update_every steps.
      step += team * single * infer + single * update;
      break;
    case NetworkLayout::kLeaderAndCopies: {
      // Allies take part from the second lifetime on.
      const double with_allies =
          c.run.lifetimes > 1 ? (c.run.lifetimes - 1.0) / c.run.lifetimes : 0;
      step += single * (infer + update) + with_allies * c.world.env.allies * single * infer;
      break;
    }
  }
  return step;
}

RunEstimate EstimateRunParts(const Config& c, const EstimateRates& rates) {
  const double train_steps = static_cast<double>(c.run.training_episodes()) * c.world.env.steps;
  const double eval_steps = static_cast<double>(c.run.eval_episodes) * c.world.env.steps;
  Config eval = c;
  eval.dqn.batch_size = 0;  // no updates in evaluation
  eval.run.lifetimes = 1 << 20;
  return {train_steps * EstimateTrainStepSeconds(c, rates),
          eval_steps * EstimateTrainStepSeconds(eval, rates)};
}

double EstimateRunSeconds(const Config& c, const EstimateRates& rates) {
  return EstimateRunParts(c, rates).total();
}

TimeFactors Calibration::For(const std::string& cpu_model, const std::string& approach,
                             std::string* note) const {
  auto mean_of = [](const std::vector<TimeFactors>& v) {
    TimeFactors m{0, 0};
    for (const auto& f : v) m.train += f.train / v.size(), m.eval += f.eval / v.size();
    return v.empty() ? TimeFactors{} : m;
  };
  const auto cpu = cpus.find(cpu_model);
  if (cpu != cpus.end()) {
    if (auto a = cpu->second.find(approach); a != cpu->second.end()) return a->second;
    std::vector<TimeFactors> all;
    for (const auto& [_, f] : cpu->second) all.push_back(f);
    if (note) *note = "no calibration of " + approach + " on " + cpu_model + ": its other approaches' mean";
    return mean_of(all);
  }
  std::vector<TimeFactors> same, all;
  for (const auto& [_, per] : cpus) {
    for (const auto& [a, f] : per) {
      all.push_back(f);
      if (a == approach) same.push_back(f);
    }
  }
  if (note && !cpus.empty()) *note = "no calibration for CPU '" + cpu_model + "': the mean of the calibrated CPUs'";
  return mean_of(same.empty() ? all : same);
}

Calibration ParseCalibration(const std::string& text, const std::string& path) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(path + ": " + what + " (python3 -m forage_report calibrate writes it)");
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or a number's overflow
    fail(std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "forage-calibration-1") {
    fail("format: not \"forage-calibration-1\"");
  }
  if (!j.contains("cpus") || !j["cpus"].is_object()) fail("cpus: missing or not a table");
  Calibration c;
  for (const auto& [cpu, per] : j["cpus"].items()) {
    if (!per.is_object()) fail("cpus." + cpu + ": not a table");
    for (const auto& [approach, f] : per.items()) {
      const std::string key = "cpus." + cpu + "." + approach;
      TimeFactors t;
      for (auto [name, field] : {std::pair{"train", &t.train}, std::pair{"eval", &t.eval}}) {
        if (!f.is_object() || !f.contains(name) || !f[name].is_number()) {
          fail(key + "." + name + ": missing or not a number");
        }
        *field = f[name].get<double>();
        if (!std::isfinite(*field) || *field <= 0 || *field > 1000) {
          fail(key + "." + name + ": not a factor in (0, 1000]");
        }
      }
      c.cpus[cpu][approach] = t;
    }
  }
  c.source = path + " (" + j.value("fitted_from", std::string("?")) + ")";
  return c;
}

Calibration LoadCalibration() {
  std::vector<std::string> paths = {kCalibrationFile};
#ifdef FORAGE_SOURCE_DIR
  paths.push_back(std::string(FORAGE_SOURCE_DIR) + "/" + kCalibrationFile);
#endif
  for (const std::string& path : paths) {
    std::ifstream in(path);
    if (!in) continue;
    std::stringstream text;
    text << in.rdbuf();
    return ParseCalibration(text.str(), path);
  }
  return {};
}

double ExpectedRunSeconds(const Config& c, const Calibration& calibration,
                          const std::string& cpu_model, std::string* note) {
  const RunEstimate floor = EstimateRunParts(c);
  const TimeFactors f = calibration.For(cpu_model, c.run.approach, note);
  return floor.train_s * f.train + floor.eval_s * f.eval;
}

std::int64_t ReplaySlots(const Config& c, int transitions_per_step) {
  const std::int64_t steps =
      static_cast<std::int64_t>(c.run.training_episodes()) * c.world.env.steps;
  return std::max<std::int64_t>(
      1, std::min<std::int64_t>(c.dqn.replay_capacity, steps * transitions_per_step));
}

MemoryEstimate EstimatePeakMemory(const Config& c) {
  const std::int64_t team = 1 + c.world.env.allies;
  const std::int64_t window = c.world.env.window();
  const std::int64_t side = (window - 3) / 2 + 1;
  const NetworkParams& n = c.network;
  auto params = [&](std::int64_t in_channels, std::int64_t heads) {
    return in_channels * n.conv1_channels * 9 + n.conv1_channels +
           n.conv1_channels * n.conv2_channels * 9 + n.conv2_channels +
           side * side * n.conv2_channels * n.hidden + n.hidden + n.hidden * heads * 4 + heads * 4;
  };
  // A replay slot: observation and next observation (float), action (int64), reward.
  auto slot = [&](std::int64_t in_channels, std::int64_t heads) {
    return 2 * in_channels * window * window * 4 + heads * (8 + 4);
  };
  MemoryEstimate m;
  const std::int64_t slots = ReplaySlots(c);
  // Online and target networks, gradients and Adam's two moments: 5 copies of float.
  const std::int64_t per_learner = 5 * 4;
  const ApproachRow* row = FindApproachRow(c.run.approach);
  if (!row) throw std::invalid_argument(NoModel(c.run.approach));
  switch (row->layout) {
    case NetworkLayout::kOnePerAgent:
      m.replay = team * slots * slot(kObsChannels, 1);
      m.networks = team * per_learner * params(kObsChannels, 1);
      break;
    case NetworkLayout::kCentral:
      m.replay = slots * slot(kObsChannels * team, team);
      m.networks = per_learner * params(kObsChannels * team, team);
      break;
    case NetworkLayout::kShared:
      m.replay = ReplaySlots(c, static_cast<int>(team)) * slot(kObsChannels, 1);
      m.networks = per_learner * params(kObsChannels, 1);
      break;
    case NetworkLayout::kLeaderAndCopies:
      m.replay = slots * slot(kObsChannels, 1);
      // The leader, and each ally's mutated copy, stacked once more for batched inference.
      m.networks = per_learner * params(kObsChannels, 1) +
                   2 * c.world.env.allies * 4 * params(kObsChannels, 1);
      break;
  }
  // The grid, and one byte a cell per agent for the cells it visited (roles.csv).
  const std::int64_t agents = team + c.world.env.adversaries;
  m.grid = static_cast<std::int64_t>(c.world.env.size) * c.world.env.size * (16 + agents);
  m.base = 300ll << 20;  // LibTorch and the process, measured at about 250 MB resident
  return m;
}

std::string FormatBytes(std::int64_t bytes) {
  char buf[32];
  if (bytes >= (1ll << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GB", bytes / double(1ll << 30));
  } else {
    std::snprintf(buf, sizeof buf, "%.0f MB", bytes / double(1ll << 20));
  }
  return buf;
}

}  // namespace forage
