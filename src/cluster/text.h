// The small text helpers the cluster files share: trimming and splitting the output of
// sbatch, batch scripts and task logs, and the one safe name a job and its files take.
// Internal to src/cluster (namespace forage::cluster), not part of its API.
#pragma once

#include <string>
#include <vector>

namespace forage::cluster {

// `s` without leading and trailing blanks (space, tab, CR, LF).
std::string Trim(const std::string& s);

// The lines of `text`, without their '\n'.
std::vector<std::string> SplitLines(const std::string& text);

// The fields of `s` between each `sep` (empty ones kept; "" gives one empty field).
std::vector<std::string> SplitAt(const std::string& s, char sep);

// `s` with every character but [A-Za-z0-9._-] made '_': a name both Slurm's job name
// and a file name take ("suite" when `s` is empty).
std::string SafeName(const std::string& s);

}  // namespace forage::cluster
