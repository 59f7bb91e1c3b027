#pragma once
// The sweep's result store: one SQLite file, one row per finished run, each row committed on its
// own (an interrupted sweep loses no finished run). Tables: `meta` (format, schema version, the
// experiment's fingerprint) and `runs` (keyed by the deterministic run key). A file that is not a
// recede bench database (corrupt, or another program's SQLite) is refused with a clear error.
// Units: seconds, radians.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace recede::cli {

/// One finished run. `run_key` = "<pipeline>/<family>/<problem>/<run>" (deterministic).
struct RunRecord {
  std::string run_key, pipeline, planner, collision, controller, family, problem;
  int run = 0;
  std::int64_t seed = 0;
  bool solved = false;          ///< planner solved AND the independent validator accepted
  bool planner_solved = false;  ///< the planner's own status
  std::string planner_status, validator_note, endpoint_limits;
  double planning_time_s = 0.0;
  double path_length_rad = 0.0;  ///< NaN when the planner did not solve
  std::int64_t waypoints = 0;
  std::int64_t collision_checks = 0;
  std::string controller_status;  ///< "" without a controller
  double execution_time_s = 0.0;  ///< NaN without a controller run
  double final_error_rad = 0.0;   ///< NaN without a controller run
  double time_limit_s = 0.0;
  std::string shard;  ///< "I/N" or "" (single process)
};

class BenchDb final {
 public:
  /// Opens (create = true: creates when missing) and checks the file is a recede bench database.
  /// `fingerprint` "" = accept any experiment; otherwise it must match the stored one (a new
  /// file stores it). Throws Error(kUsage) naming the file on any problem.
  BenchDb(const std::filesystem::path& file, bool create, const std::string& fingerprint);
  ~BenchDb();
  BenchDb(const BenchDb&) = delete;
  BenchDb& operator=(const BenchDb&) = delete;

  const std::string& fingerprint() const { return fingerprint_; }
  std::set<std::string> finished_keys() const;
  /// Inserts and commits one row (a key already present is an error).
  void insert(const RunRecord& r);
  /// Inserts unless the key is present; returns false when it was (the row is left as it was).
  bool insert_if_absent(const RunRecord& r);
  /// Every row, sorted by run key.
  std::vector<RunRecord> runs() const;
  /// Groups the following inserts into one transaction (merge); commit() ends it.
  void begin();
  void commit();
  void set_meta(const std::string& key, const std::string& value);
  std::string meta(const std::string& key) const;  ///< "" when absent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path file_;
  std::string fingerprint_;
};

/// One OMPL benchmark log per problem (an "experiment" whose "planners" are the pipelines), in the
/// format `ompl_benchmark_statistics` reads into a Planner Arena database. Returns the files.
std::vector<std::filesystem::path> write_ompl_logs(const std::vector<RunRecord>& runs,
                                                   const std::filesystem::path& dir,
                                                   const std::string& experiment_name);

}  // namespace recede::cli
