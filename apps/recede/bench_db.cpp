// SQLite result store and OMPL benchmark-log writer for the sweep runner (bench_db.hpp).
#include "bench_db.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <sqlite3.h>
#include <sstream>
#include <unistd.h>

#include <recede/error.hpp>
#include <recede/version.hpp>

#include "stats.hpp"

namespace recede::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "recede-bench";
constexpr const char* kSchemaVersion = "1";

// Column order of `runs` (after run_key); bind/read use the same order.
constexpr const char* kColumns =
    "run_key, pipeline, planner, collision, controller, family, problem, run, seed, solved, "
    "planner_solved, planner_status, validator_note, endpoint_limits, planning_time_s, "
    "path_length_rad, waypoints, collision_checks, controller_status, execution_time_s, "
    "final_error_rad, time_limit_s, shard";

constexpr const char* kCreate =
    "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "CREATE TABLE IF NOT EXISTS runs (run_key TEXT PRIMARY KEY, pipeline TEXT NOT NULL, "
    "planner TEXT NOT NULL, collision TEXT NOT NULL, controller TEXT NOT NULL, family TEXT NOT "
    "NULL, problem TEXT NOT NULL, run INTEGER NOT NULL, seed INTEGER NOT NULL, solved INTEGER NOT "
    "NULL, planner_solved INTEGER NOT NULL, planner_status TEXT NOT NULL, validator_note TEXT NOT "
    "NULL, endpoint_limits TEXT NOT NULL, planning_time_s REAL NOT NULL, path_length_rad REAL, "
    "waypoints INTEGER NOT NULL, collision_checks INTEGER NOT NULL, controller_status TEXT NOT "
    "NULL, execution_time_s REAL, final_error_rad REAL, time_limit_s REAL NOT NULL, shard TEXT NOT "
    "NULL, finished_at TEXT NOT NULL DEFAULT (datetime('now')));";

[[noreturn]] void db_error(const fs::path& file, const std::string& what) {
  throw Error("bench: " + file.string() + ": " + what, ExitCode::kUsage);
}

class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql, const fs::path& file) : file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      db_error(file, std::string("SQLite: ") + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  void text(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void integer(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void real(int i, double v) {
    if (std::isfinite(v))
      sqlite3_bind_double(stmt_, i, v);
    else
      sqlite3_bind_null(stmt_, i);
  }
  std::string col_text(int i) const {
    const unsigned char* t = sqlite3_column_text(stmt_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  double col_real(int i) const {
    return sqlite3_column_type(stmt_, i) == SQLITE_NULL ? std::nan("")
                                                        : sqlite3_column_double(stmt_, i);
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  fs::path file_;
};

}  // namespace

struct BenchDb::Impl {
  sqlite3* db = nullptr;
  ~Impl() { sqlite3_close(db); }
  void exec(const std::string& sql, const fs::path& file) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      db_error(file, "SQLite: " + msg);
    }
  }
};

BenchDb::BenchDb(const fs::path& file, bool create, const std::string& fingerprint)
    : impl_(std::make_unique<Impl>()), file_(file) {
  std::error_code ec;
  const bool existed = fs::exists(file, ec);
  if (!existed && !create) db_error(file, "no such file");
  if (existed && !fs::is_regular_file(file, ec)) db_error(file, "not a regular file");
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(file.c_str(), &impl_->db, flags, nullptr) != SQLITE_OK)
    db_error(file, std::string("cannot open: ") + sqlite3_errmsg(impl_->db));
  sqlite3_busy_timeout(impl_->db, 10000);
  const bool empty = !existed || fs::file_size(file, ec) == 0;
  if (!empty) {
    // Reading the schema is what fails on a corrupt or non-SQLite file.
    char* err = nullptr;
    int has_meta = 0;
    auto cb = [](void* out, int, char**, char**) -> int {
      *static_cast<int*>(out) = 1;
      return 0;
    };
    if (sqlite3_exec(impl_->db, "SELECT name FROM sqlite_master WHERE type='table' AND name='meta'",
                     cb, &has_meta, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(impl_->db);
      sqlite3_free(err);
      db_error(file, "not a recede bench database (SQLite: " + msg + ")");
    }
    if (!has_meta)
      db_error(file, "not a recede bench database (an SQLite file without recede's 'meta' table)");
    const std::string format = meta("format");
    if (format != kFormat)
      db_error(file, "not a recede bench database (meta.format = '" + format + "', expected '" +
                         kFormat + "')");
    if (meta("schema_version") != kSchemaVersion)
      db_error(file, "recede bench database schema version '" + meta("schema_version") +
                         "', this recede reads version " + kSchemaVersion);
    fingerprint_ = meta("experiment_fingerprint");
    if (!fingerprint.empty() && fingerprint_ != fingerprint)
      db_error(file,
               "written by a different experiment (fingerprint " + fingerprint_ + ", this one " +
                   fingerprint +
                   "): use another --out folder, or delete the file to start the sweep afresh");
    return;
  }
  impl_->exec("PRAGMA journal_mode=WAL;", file);
  impl_->exec(kCreate, file);
  set_meta("format", kFormat);
  set_meta("schema_version", kSchemaVersion);
  set_meta("recede_version", RECEDE_VERSION_STRING);
  fingerprint_ = fingerprint;
  set_meta("experiment_fingerprint", fingerprint);
}

BenchDb::~BenchDb() = default;

void BenchDb::begin() { impl_->exec("BEGIN IMMEDIATE;", file_); }

void BenchDb::commit() { impl_->exec("COMMIT;", file_); }

void BenchDb::set_meta(const std::string& key, const std::string& value) {
  Stmt s(impl_->db, "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", file_);
  s.text(1, key);
  s.text(2, value);
  if (sqlite3_step(s.get()) != SQLITE_DONE)
    db_error(file_, std::string("SQLite: ") + sqlite3_errmsg(impl_->db));
}

std::string BenchDb::meta(const std::string& key) const {
  Stmt s(impl_->db, "SELECT value FROM meta WHERE key = ?", file_);
  s.text(1, key);
  return sqlite3_step(s.get()) == SQLITE_ROW ? s.col_text(0) : std::string();
}

std::set<std::string> BenchDb::finished_keys() const {
  std::set<std::string> keys;
  Stmt s(impl_->db, "SELECT run_key FROM runs", file_);
  while (sqlite3_step(s.get()) == SQLITE_ROW) keys.insert(s.col_text(0));
  return keys;
}

namespace {

bool insert_row(sqlite3* db, const RunRecord& r, const fs::path& file, bool ignore) {
  Stmt s(db,
         std::string(ignore ? "INSERT OR IGNORE" : "INSERT") + " INTO runs (" + kColumns +
             ") VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
         file);
  int i = 1;
  s.text(i++, r.run_key);
  s.text(i++, r.pipeline);
  s.text(i++, r.planner);
  s.text(i++, r.collision);
  s.text(i++, r.controller);
  s.text(i++, r.family);
  s.text(i++, r.problem);
  s.integer(i++, r.run);
  s.integer(i++, r.seed);
  s.integer(i++, r.solved ? 1 : 0);
  s.integer(i++, r.planner_solved ? 1 : 0);
  s.text(i++, r.planner_status);
  s.text(i++, r.validator_note);
  s.text(i++, r.endpoint_limits);
  s.real(i++, r.planning_time_s);
  s.real(i++, r.path_length_rad);
  s.integer(i++, r.waypoints);
  s.integer(i++, r.collision_checks);
  s.text(i++, r.controller_status);
  s.real(i++, r.execution_time_s);
  s.real(i++, r.final_error_rad);
  s.real(i++, r.time_limit_s);
  s.text(i++, r.shard);
  if (sqlite3_step(s.get()) != SQLITE_DONE)
    db_error(file, "SQLite: " + std::string(sqlite3_errmsg(db)) + " (run " + r.run_key + ")");
  return sqlite3_changes(db) > 0;
}

}  // namespace

void BenchDb::insert(const RunRecord& r) { insert_row(impl_->db, r, file_, false); }

bool BenchDb::insert_if_absent(const RunRecord& r) { return insert_row(impl_->db, r, file_, true); }

std::vector<RunRecord> BenchDb::runs() const {
  std::vector<RunRecord> out;
  Stmt s(impl_->db, std::string("SELECT ") + kColumns + " FROM runs ORDER BY run_key", file_);
  while (sqlite3_step(s.get()) == SQLITE_ROW) {
    RunRecord r;
    int i = 0;
    r.run_key = s.col_text(i++);
    r.pipeline = s.col_text(i++);
    r.planner = s.col_text(i++);
    r.collision = s.col_text(i++);
    r.controller = s.col_text(i++);
    r.family = s.col_text(i++);
    r.problem = s.col_text(i++);
    r.run = sqlite3_column_int(s.get(), i++);
    r.seed = sqlite3_column_int64(s.get(), i++);
    r.solved = sqlite3_column_int(s.get(), i++) != 0;
    r.planner_solved = sqlite3_column_int(s.get(), i++) != 0;
    r.planner_status = s.col_text(i++);
    r.validator_note = s.col_text(i++);
    r.endpoint_limits = s.col_text(i++);
    r.planning_time_s = s.col_real(i++);
    r.path_length_rad = s.col_real(i++);
    r.waypoints = sqlite3_column_int64(s.get(), i++);
    r.collision_checks = sqlite3_column_int64(s.get(), i++);
    r.controller_status = s.col_text(i++);
    r.execution_time_s = s.col_real(i++);
    r.final_error_rad = s.col_real(i++);
    r.time_limit_s = s.col_real(i++);
    r.shard = s.col_text(i++);
    out.push_back(std::move(r));
  }
  return out;
}

namespace {

/// OMPL log numbers: 9 significant digits, "nan" when not finite.
std::string log_num(double v) { return format_number(v, 9, "nan"); }

std::string one_token(std::string s) {
  for (char& c : s)
    if (c == ' ' || c == '\t' || c == '\n') c = '_';
  return s.empty() ? std::string("_") : s;
}

}  // namespace

std::vector<fs::path> write_ompl_logs(const std::vector<RunRecord>& runs, const fs::path& dir,
                                      const std::string& experiment_name) {
  // problem -> pipeline -> runs (runs sorted by index).
  std::map<std::string, std::map<std::string, std::vector<const RunRecord*>>> by_problem;
  for (const RunRecord& r : runs) by_problem[r.family + "/" + r.problem][r.pipeline].push_back(&r);
  fs::create_directories(dir);
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::gmtime(&now));
  std::vector<fs::path> files;
  for (auto& [problem, pipelines] : by_problem) {
    std::string stem = problem;
    for (char& c : stem)
      if (c == '/') c = '.';
    const fs::path file = dir / (stem + ".log");
    std::ofstream os(file);
    if (!os) throw Error("bench: cannot write " + file.string(), ExitCode::kUsage);
    std::size_t max_runs = 0;
    double total = 0.0, time_limit = 0.0;
    std::int64_t seed = 0;
    for (auto& [name, rs] : pipelines) {
      std::sort(rs.begin(), rs.end(),
                [](const RunRecord* a, const RunRecord* b) { return a->run < b->run; });
      max_runs = std::max(max_runs, rs.size());
      for (const RunRecord* r : rs) {
        total += r->planning_time_s;
        time_limit = r->time_limit_s;
      }
      if (!rs.empty()) seed = rs.front()->seed - rs.front()->run;
    }
    os << "recede version " << RECEDE_VERSION_STRING << "\n";
    os << "Experiment " << one_token(experiment_name + ":" + problem) << "\n";
    os << "1 experiment properties\n";
    os << "problem TEXT = " << problem << "\n";
    os << "Running on " << host << "\n";
    os << "Starting at " << date << "\n";
    os << "<<<|\nrecede bench sweep: MotionBenchMaker problem " << problem
       << "; solved = planner solved and the independent fcl validator (reference meshes) "
          "accepted the path\n|>>>\n";
    os << "<<<|\n|>>>\n";
    os << seed << " is the random seed\n";
    os << log_num(time_limit) << " seconds per run\n";
    os << "0 MB per run\n";
    os << max_runs << " runs per planner\n";
    os << log_num(total) << " seconds spent to collect the data\n";
    os << "0 enum types\n";
    os << pipelines.size() << " planners\n";
    for (auto& [name, rs] : pipelines) {
      const RunRecord& f = *rs.front();
      os << one_token(name) << "\n";
      os << "3 common properties\n";
      os << "planner = " << f.planner << "\n";
      os << "collision = " << f.collision << "\n";
      os << "controller = " << (f.controller.empty() ? "none" : f.controller) << "\n";
      os << "8 properties for each run\n";
      os << "time REAL\nsolved BOOLEAN\nplanner solved BOOLEAN\nsolution length REAL\n"
            "waypoints INTEGER\ncollision checks INTEGER\nseed INTEGER\nexecution time REAL\n";
      os << rs.size() << " runs\n";
      for (const RunRecord* r : rs)
        os << log_num(r->planning_time_s) << "; " << (r->solved ? 1 : 0) << "; "
           << (r->planner_solved ? 1 : 0) << "; " << log_num(r->path_length_rad) << "; "
           << r->waypoints << "; " << r->collision_checks << "; " << r->seed << "; "
           << log_num(r->execution_time_s) << "; \n";
      os << ".\n";
    }
    files.push_back(file);
  }
  return files;
}

}  // namespace recede::cli
