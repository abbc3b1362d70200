// The episode trace format shared by `forage simulate` and evaluation replays:
// trace.csv (a row per agent per step) and resources.csv (the resources at reset).
#pragma once

#include <span>
#include <string>

#include "env/world.h"

namespace forage {

class TraceWriter {
 public:
  TraceWriter();
  // Step-0 rows (spawn positions) and the episode's resources, from a freshly reset world.
  void BeginEpisode(const World& world, int episode);
  // Rows for step t >= 1: positions after the move, the move, the outcome.
  void AddStep(const World& world, int step, std::span<const Action> actions,
               std::span<const StepOutcome> outcomes);
  // Writes dir/trace.csv and dir/resources.csv atomically.
  void Write(const std::string& dir) const;
  const std::string& TraceCsv() const { return trace_; }
  const std::string& ResourcesCsv() const { return resources_; }

 private:
  int episode_ = 0;
  std::string trace_;
  std::string resources_;
};

}  // namespace forage
