// The result tables of a run (docs/results-format.md) and the manifest's common parts:
// one writer of each, for forage run (train/execute.cc) and external teams
// (train/external.h).
#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "config/config.h"
#include "env/world.h"
#include "learn/team.h"
#include "results/manifest.h"
#include "train/episode.h"

namespace forage {

// ISO 8601 in UTC, to the second: when a run started and ended (provenance only).
std::string UtcTime(std::chrono::system_clock::time_point t);

// The manifest's "config" object, from the same declarations as the TOML: table by table,
// with run.seeds replaced by the run's one seed.
nlohmann::ordered_json ConfigJson(const Config& config, std::int64_t seed);

// rewards.csv (training totals) and roles.csv (training, then evaluation), per team agent.
// Without TRAIN (a team trained elsewhere): rewards.csv is its header, roles.csv the
// evaluation rows.
std::pair<std::string, std::string> AgentTables(const World& world,
                                                const std::vector<AgentTotals>* train,
                                                const std::vector<AgentTotals>& eval);

// cost.csv: what the learners did and the CPU seconds.
std::string CostCsv(std::int64_t train_steps, const LearnCost& cost, double train_cpu,
                    double cpu_total);

// The facts that decide the bits and the machine's, as the manifest records them.
void RecordFacts(results::Manifest& m);

}  // namespace forage
