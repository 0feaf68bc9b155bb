#include "apps/ab_command.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <stdexcept>

namespace chicane::apps {

int RunAbCommand(const experiments::AbOptions& o, std::ostream& out, std::ostream& progress) {
  std::string why;
  if (!o.IsValid(&why)) throw std::runtime_error("ab: " + why);
  std::filesystem::create_directories(o.out_dir);
  const experiments::AbResult r = experiments::RunAb(o, &progress);
  const std::string path = o.out_dir + "/ab.json";
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << std::setw(2) << experiments::AbResultJson(o, r) << "\n";
  experiments::PrintAbTable(o, r, out);
  out << "wrote " << path << "; plots: /usr/bin/python3 experiments/plot_ab.py " << o.out_dir << "\n";
  return r.failed_runs == 0 ? 0 : 2;
}

}  // namespace chicane::apps
