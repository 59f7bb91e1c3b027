#include <cstdio>
#include <fstream>
#include <sstream>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/trajectory.hpp>

namespace recede {

void write_trajectory_csv(const std::filesystem::path& file, const Trajectory& trajectory,
                          const std::vector<std::string>& joint_names) {
  write_file_atomic(file, [&](std::ostream& out) {
    out << "t";
    for (const char* prefix : {"q_", "qd_", "qdd_", "jerk_"})
      for (const auto& j : joint_names) out << "," << prefix << j;
    out << "\n";
    char buf[40];
    for (const auto& s : trajectory) {
      std::snprintf(buf, sizeof buf, "%.6f", s.t_s);
      out << buf;
      for (const JointVector* v : {&s.q, &s.qd, &s.qdd, &s.jerk})
        for (Eigen::Index i = 0; i < v->size(); ++i) {
          std::snprintf(buf, sizeof buf, ",%.17g", (*v)[i]);
          out << buf;
        }
      out << "\n";
    }
  });
}

Trajectory read_trajectory_csv(const std::filesystem::path& file, int dof) {
  check_input_file(file);
  std::ifstream in(file);
  if (!in) throw ConfigError("cannot open trajectory file", {file.string(), 0, 0});
  std::string line;
  Trajectory out;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1) {
      if (line.rfind("t,", 0) != 0)
        throw ConfigError("expected a header row starting with 't,'", {file.string(), 1, 1});
      continue;
    }
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    int col = 1;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(x))
        throw ConfigError("not a finite number: '" + cell + "'", {file.string(), lineno, col});
      v.push_back(x);
      col += static_cast<int>(cell.size()) + 1;
    }
    if (static_cast<int>(v.size()) != 1 + 4 * dof)
      throw ConfigError(
          "expected " + std::to_string(1 + 4 * dof) + " columns, got " + std::to_string(v.size()),
          {file.string(), lineno, 1});
    TrajectorySample s;
    s.t_s = v[0];
    s.q = Eigen::Map<const Eigen::VectorXd>(v.data() + 1, dof);
    s.qd = Eigen::Map<const Eigen::VectorXd>(v.data() + 1 + dof, dof);
    s.qdd = Eigen::Map<const Eigen::VectorXd>(v.data() + 1 + 2 * dof, dof);
    s.jerk = Eigen::Map<const Eigen::VectorXd>(v.data() + 1 + 3 * dof, dof);
    if (!out.empty() && !(s.t_s > out.back().t_s))
      throw ConfigError("time stamps must increase", {file.string(), lineno, 1});
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace recede
