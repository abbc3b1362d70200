// Writing and reading back the job array's batch script, and shell quoting for it.
// See batch_script.h.
#include "cluster/batch_script.h"

#include <cstdlib>
#include <regex>
#include <stdexcept>

#include "cluster/text.h"

namespace forage {

namespace {

// A word for bash: single-quoted, a ' inside as '\''.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

// The inverse of ShellQuote for one word of a line (quotes and backslashes).
std::string ShellUnquote(const std::string& word) {
  std::string out;
  bool quoted = false;
  for (size_t i = 0; i < word.size(); ++i) {
    const char c = word[i];
    if (quoted) {
      if (c == '\'') {
        quoted = false;
      } else {
        out += c;
      }
    } else if (c == '\'') {
      quoted = true;
    } else if (c == '\\' && i + 1 < word.size()) {
      out += word[++i];
    } else {
      out += c;
    }
  }
  return out;
}

// The value of #SBATCH --output: the log of each task in `dir`. '%' is Slurm's pattern
// character, so a literal one in dir is "%%"; with blanks it is double-quoted (sbatch
// strips the quotes).
std::string SbatchOutput(const std::string& dir) {
  std::string out;
  for (char c : dir) {
    if (c == '%') out += '%';
    out += c;
  }
  out += "/%A_%a.out";
  if (out.find_first_of(" \t") != std::string::npos) out = "\"" + out + "\"";
  return out;
}

}  // namespace

std::vector<std::vector<std::string>> GroupRuns(const std::vector<PlannedRun>& runs,
                                                int runs_per_task) {
  std::vector<std::vector<std::string>> tasks;
  std::vector<std::string> current;
  double current_s = 0;
  auto flush = [&]() {
    if (!current.empty()) tasks.push_back(std::move(current));
    current.clear();
    current_s = 0;
  };
  for (const PlannedRun& r : runs) {
    if (r.complete) continue;
    if (runs_per_task > 0) {
      current.push_back(r.id);
      if (static_cast<int>(current.size()) == runs_per_task) flush();
      continue;
    }
    if (r.estimate_s >= kTaskTargetSeconds) {
      flush();
      tasks.push_back({r.id});
      continue;
    }
    if (!current.empty() && current_s + r.estimate_s > kTaskTargetSeconds) flush();
    current.push_back(r.id);
    current_s += r.estimate_s;
  }
  flush();
  return tasks;
}

std::string BatchScript(const std::vector<std::vector<std::string>>& tasks,
                        const SubmitOptions& o) {
  if (tasks.empty()) throw std::invalid_argument("no runs to submit");
  static const std::regex kPartition(R"([A-Za-z0-9_.,-]+)");
  static const std::regex kTime(
      R"(([0-9]+(-[0-9]+)?(:[0-9]+){0,2})|UNLIMITED|INFINITE|unlimited|infinite)");
  if (!o.partition.empty() && !std::regex_match(o.partition, kPartition)) {
    throw std::invalid_argument("--partition '" + o.partition + "': not a partition name");
  }
  if (!o.time.empty() && !std::regex_match(o.time, kTime)) {
    throw std::invalid_argument("--time '" + o.time +
                                "': not a Slurm time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM:SS)");
  }
  if (o.out_dir.find('"') != std::string::npos || o.out_dir.find('\n') != std::string::npos) {
    throw std::invalid_argument("the results directory's path cannot hold '\"' or a newline");
  }
  size_t runs = 0;
  for (const auto& t : tasks) runs += t.size();
  std::string s;
  s += "#!/bin/bash\n";
  s += "# Written by `forage submit`: suite " + o.suite_name + ", " + std::to_string(runs) +
       " run(s) in " + std::to_string(tasks.size()) + " array task(s).\n";
  s += "# Each task runs the code path of a local run on its runs:\n";
  s += "#   forage run SUITE --out DIR --jobs 1 --only ID [--only ID ...]\n";
  s += "#SBATCH --job-name=forage-" + cluster::SafeName(o.suite_name) + "\n";
  s += "#SBATCH --array=0-" + std::to_string(tasks.size() - 1) +
       (o.array_limit > 0 ? "%" + std::to_string(o.array_limit) : "") + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=1\n";
  s += "#SBATCH --output=" + SbatchOutput(SlurmDir(o.out_dir)) + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) s += "#SBATCH --time=" + o.time + "\n";
  s += "set -u\n";
  s += "forage=" + ShellQuote(o.forage_binary) + "\n";
  s += "suite=" + ShellQuote(o.suite_path) + "\n";
  s += "out=" + ShellQuote(o.out_dir) + "\n";
  // One run id per line (a cell name holds no newline), and where each task's runs
  // start: task t runs runs[first[t]] .. runs[first[t+1] - 1], one --only per id.
  s += "# The run ids, one per line; task t runs runs[first[t]] .. runs[first[t+1]-1].\n";
  s += "runs=(\n";
  for (const auto& t : tasks) {
    for (const std::string& id : t) s += "  " + ShellQuote(id) + "\n";
  }
  s += ")\n";
  s += "first=(";
  size_t at = 0;
  for (const auto& t : tasks) {
    s += std::to_string(at) + " ";
    at += t.size();
  }
  s += std::to_string(at) + ")\n";
  s += "task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task}\n";
  s += "[ \"$task\" -lt $((${#first[@]} - 1)) ] || "
       "{ echo \"no runs for task $task\" >&2; exit 2; }\n";
  s += "job=${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-0}}_$task\n";
  s += "echo \"forage-task: start job=$job host=$(hostname -s) pid=$$\"\n";
  s += "only=()\n";
  s += "for ((i = first[task]; i < first[task + 1]; i++)); do\n";
  s += "  echo \"forage-task: run ${runs[$i]}\"\n";
  s += "  only+=(--only \"${runs[$i]}\")\n";
  s += "done\n";
  s += "\"$forage\" run \"$suite\" --out \"$out\" --jobs 1 \"${only[@]}\"\n";
  s += "rc=$?\n";
  s += "echo \"forage-task: end job=$job rc=$rc\"\n";
  s += "exit $rc\n";
  return s;
}

std::string SlurmDir(const std::string& out_dir) { return out_dir + "/.slurm"; }

std::vector<std::vector<std::string>> ScriptTasks(const std::string& script) {
  std::vector<std::string> ids;
  std::vector<size_t> first;
  bool in_runs = false, have_runs = false;
  for (const std::string& raw : cluster::SplitLines(script)) {
    const std::string line = cluster::Trim(raw);
    if (in_runs) {
      if (line == ")") {
        in_runs = false;
        have_runs = true;
      } else if (!line.empty() && line[0] != '#') {
        ids.push_back(ShellUnquote(line));
      }
    } else if (line == "runs=(") {
      in_runs = true;
    } else if (have_runs && line.rfind("first=(", 0) == 0 && line.back() == ')') {
      for (const std::string& n : cluster::SplitAt(line.substr(7, line.size() - 8), ' ')) {
        if (!n.empty()) first.push_back(std::strtoul(n.c_str(), nullptr, 10));
      }
      break;
    }
  }
  // Not one of ours unless the task bounds cover the ids exactly, in order.
  if (first.size() < 2 || first.front() != 0 || first.back() != ids.size()) return {};
  std::vector<std::vector<std::string>> tasks;
  for (size_t t = 0; t + 1 < first.size(); ++t) {
    if (first[t + 1] <= first[t]) return {};
    tasks.emplace_back(ids.begin() + static_cast<long>(first[t]),
                       ids.begin() + static_cast<long>(first[t + 1]));
  }
  return tasks;
}

}  // namespace forage
