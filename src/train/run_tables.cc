// The result tables of a run (results-format.md), shared by forage run (train/execute.cc)
// and external teams (train/external.cc): one writer of each file.
#include "train/run_tables.h"

#include <ctime>

#include "core/files.h"
#include "results/table.h"

namespace forage {
using results::Table;

namespace {

std::string I(std::int64_t v) { return std::to_string(v); }

struct AgentRow {
  const char* phase;
  AgentId id;
  const AgentTotals* totals;
};

// Over training, per team agent: resources and reward parts.
Table<AgentRow> RewardsTable(const World& w) {
  Table<AgentRow> t;
  t.Column("agent", [](const AgentRow& r) { return I(r.id); });
  t.Column("role", [&w](const AgentRow& r) { return std::string(RoleName(w.role(r.id))); });
  t.Column("resources", [](const AgentRow& r) { return I(r.totals->resources); });
  t.Column("r_c", [](const AgentRow& r) { return Num(r.totals->r_c); });
  t.Column("r_e", [](const AgentRow& r) { return Num(r.totals->r_e); });
  t.Column("r_a", [](const AgentRow& r) { return Num(r.totals->r_a); });
  return t;
}

// Per team agent, from training and from evaluation: resources, the reward parts and
// their shares of the agent's total reward (the paper's Fig. 3), where it collects
// (mean distance to the nearest adversary and teammate at its collections), and how
// much ground it covers (distinct cells per episode). Empty fields where undefined.
Table<AgentRow> RolesTable(const World& w) {
  auto ratio = [](double a, double b) { return b > 0 ? Num(a / b) : std::string(); };
  auto total = [](const AgentTotals& a) { return a.r_c + a.r_e + a.r_a; };
  Table<AgentRow> t;
  t.Column("phase", [](const AgentRow& r) { return std::string(r.phase); });
  t.Column("agent", [](const AgentRow& r) { return I(r.id); });
  t.Column("role", [&w](const AgentRow& r) { return std::string(RoleName(w.role(r.id))); });
  t.Column("episodes", [](const AgentRow& r) { return I(r.totals->episodes); });
  t.Column("resources", [](const AgentRow& r) { return I(r.totals->resources); });
  t.Column("r_c", [](const AgentRow& r) { return Num(r.totals->r_c); });
  t.Column("r_e", [](const AgentRow& r) { return Num(r.totals->r_e); });
  t.Column("r_a", [](const AgentRow& r) { return Num(r.totals->r_a); });
  t.Column("share_c", [=](const AgentRow& r) { return ratio(r.totals->r_c, total(*r.totals)); });
  t.Column("share_e", [=](const AgentRow& r) { return ratio(r.totals->r_e, total(*r.totals)); });
  t.Column("share_a", [=](const AgentRow& r) { return ratio(r.totals->r_a, total(*r.totals)); });
  t.Column("mean_d_adversary", [=](const AgentRow& r) {
    return ratio(r.totals->d_adversary_sum, r.totals->d_adversary_count);
  });
  t.Column("mean_d_teammate", [=](const AgentRow& r) {
    return ratio(r.totals->d_teammate_sum, r.totals->d_teammate_count);
  });
  t.Column("cells_per_episode",
           [=](const AgentRow& r) { return ratio(r.totals->cells_visited, r.totals->episodes); });
  return t;
}

struct CostRow {
  std::string metric, value, unit;
};

Table<CostRow> CostTable() {
  Table<CostRow> t;
  t.Column("metric", [](const CostRow& r) { return r.metric; });
  t.Column("value", [](const CostRow& r) { return r.value; });
  t.Column("unit", [](const CostRow& r) { return r.unit; });
  return t;
}

}  // namespace

std::string UtcTime(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::ordered_json ConfigJson(const Config& config, std::int64_t seed) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const ParamSpec& p : AllParams()) {
    if (!Recorded(p, config)) continue;
    const ParamValue v =
        p.table == "run" && p.key == "seeds" ? ParamValue(IntList{seed}) : p.get(config);
    nlohmann::ordered_json& slot = out[std::string(p.table)][std::string(p.key)];
    std::visit([&](const auto& x) { slot = x; }, v);
  }
  return out;
}

std::pair<std::string, std::string> AgentTables(const World& world,
                                                const std::vector<AgentTotals>* train,
                                                const std::vector<AgentTotals>& eval) {
  const Table<AgentRow> rewards_table = RewardsTable(world), roles_table = RolesTable(world);
  std::string rewards_csv = rewards_table.Header(), roles_csv = roles_table.Header();
  if (train) {
    for (AgentId id = 0; id < world.first_adversary(); ++id) {
      rewards_csv += rewards_table.Line({"train", id, &(*train)[id]});
    }
  }
  for (const auto& [phase, totals] : {std::pair{"train", train}, std::pair{"eval", &eval}}) {
    if (!totals) continue;
    for (AgentId id = 0; id < world.first_adversary(); ++id) {
      roles_csv += roles_table.Line({phase, id, &(*totals)[id]});
    }
  }
  return {rewards_csv, roles_csv};
}

std::string CostCsv(std::int64_t train_steps, const LearnCost& c, double train_cpu,
                    double cpu_total) {
  const Table<CostRow> cost_table = CostTable();
  std::string cost_csv = cost_table.Header();
  for (const CostRow& row :
       std::vector<CostRow>{{"training_steps", I(train_steps), "steps"},
                            {"learners", I(c.learners), "networks"},
                            {"parameters_trained", I(c.parameters_trained), "parameters"},
                            {"updates", I(c.updates), "optimiser steps"},
                            {"update_samples", I(c.update_samples), "transitions"},
                            {"act_forwards", I(c.act_forwards), "network evaluations"},
                            {"sharings", I(c.sharings), "events"},
                            {"params_per_copy", I(c.params_per_copy), "parameters"},
                            {"bytes_shared", I(c.bytes_shared), "bytes"},
                            {"central_obs_bytes", I(c.central_obs_bytes), "bytes"},
                            {"central_obs_bytes_per_step",
                             I(train_steps > 0 ? c.central_obs_bytes / train_steps : 0), "bytes"},
                            {"train_cpu_s", Num(train_cpu), "seconds"},
                            {"total_cpu_s", Num(cpu_total), "seconds"}}) {
    cost_csv += cost_table.Line(row);
  }
  return cost_csv;
}

void RecordFacts(results::Manifest& m) {
  const numerics::Facts facts = NumericsFacts();
  m.numerics = facts.numerics;
  m.torch_version = facts.torch_version;
  m.blas = facts.blas;
  m.openblas = facts.openblas;
  m.blas_variant = facts.blas_variant;
  m.blas_core = facts.openblas_core + " (" + facts.openblas_config + ")";
  m.openblas_core = facts.openblas_core;
  m.onednn_version = facts.onednn_version;
  m.onednn_isa = facts.onednn_isa;
  m.aten_capability = facts.aten_capability;
  m.threads = facts.threads;
  m.openblas_coretype = numerics::CurrentPins().openblas_coretype;
  m.cpu_model = facts.cpu_model;
}

}  // namespace forage
