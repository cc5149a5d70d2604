#include "workzone/fleet/slurm.hpp"

#include <sstream>

#include "workzone/fleet/process.hpp"

namespace workzone::fleet {

std::string array_ranges(const std::vector<int>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(indices[i]);
    if (j > i) out += '-' + std::to_string(indices[j]);
    i = j + 1;
  }
  return out;
}

namespace {
std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}
}  // namespace

Result<std::string> sbatch(const std::vector<std::string>& args, const std::string& script) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(script);
  auto r = run_process(argv);
  if (!r) return tl::unexpected(r.error());
  if (r->exit_code != 0)
    return fail("sbatch " + script + " failed (exit " + std::to_string(r->exit_code) + "): " + trim(r->err));
  // --parsable prints "jobid" or "jobid;cluster".
  std::string id = trim(r->out);
  if (const auto semi = id.find(';'); semi != std::string::npos) id.resize(semi);
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    return fail("sbatch " + script + " printed no job id: '" + trim(r->out) + "'");
  return id;
}

Result<std::map<std::string, QueuedJob>> queued_jobs() {
  if (!program_available("squeue")) return fail("squeue is not installed (no Slurm client here)");
  auto r = run_process({"squeue", "--me", "-h", "-r", "-o", "%F|%K|%T"});
  if (!r) return tl::unexpected(r.error());
  if (r->exit_code != 0)
    return fail("squeue failed (exit " + std::to_string(r->exit_code) + "): " + trim(r->err));
  std::map<std::string, QueuedJob> out;
  std::stringstream lines(r->out);
  std::string line;
  while (std::getline(lines, line)) {
    std::stringstream fields(line);
    QueuedJob j;
    std::getline(fields, j.job, '|');
    std::getline(fields, j.task, '|');
    std::getline(fields, j.state, '|');
    j.state = trim(j.state);
    if (j.job.empty()) continue;
    if (j.task == "N/A") j.task.clear();
    out[j.task.empty() ? j.job : j.job + "_" + j.task] = j;
  }
  return out;
}

}  // namespace workzone::fleet
