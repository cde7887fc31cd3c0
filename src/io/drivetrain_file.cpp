#include "flexdyn/io/drivetrain_file.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "flexdyn/exception.hpp"
#include "friction_reader.hpp"

namespace flexdyn {
namespace {

class LineReader {
 public:
  LineReader(std::string source, int line, std::vector<std::string> words)
      : source_(std::move(source)), line_(line), words_(std::move(words)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ModelError(source_ + ":" + std::to_string(line_) + ": " + what);
  }
  /// The i-th positional word after the keyword (before any key=value).
  const std::string& word(std::size_t i, const char* what) const {
    if (i >= words_.size() || words_[i].find('=') != std::string::npos)
      fail("'" + words_[0] + "' needs its " + what);
    return words_[i];
  }
  /// The key=value pairs from word `first` on; keys outside `allowed` are refused.
  void read_values(std::size_t first, const std::set<std::string>& allowed) {
    for (std::size_t i = first; i < words_.size(); ++i) {
      const std::string& w = words_[i];
      const auto eq = w.find('=');
      if (eq == std::string::npos) fail("'" + w + "' is not key=value");
      const std::string key = w.substr(0, eq), value = w.substr(eq + 1);
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail("unknown key '" + key + "' for '" + words_[0] + "' (known: " + list + ")");
      }
      if (values_.count(key) || text_.count(key)) fail("key '" + key + "' given twice");
      if (key == "friction") {
        text_[key] = value;
        continue;
      }
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || errno == ERANGE) fail("key '" + key + "': '" + value + "' is not a number");
      values_[key] = x;
    }
  }
  double get(const std::string& key, double fallback) const {
    const auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
  }
  double need(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) fail("'" + words_[0] + "' needs " + key + "=");
    return it->second;
  }
  bool has(const std::string& key) const { return values_.count(key) > 0; }
  std::string text(const std::string& key) const {
    const auto it = text_.find(key);
    return it == text_.end() ? std::string() : it->second;
  }

 private:
  std::string source_;
  int line_;
  std::vector<std::string> words_;
  std::map<std::string, double> values_;
  std::map<std::string, std::string> text_;
};

FrictionLaw read_friction(const LineReader& r) { return detail::read_friction_law(r.text("friction"), r); }

void read_line(DrivetrainModel& m, LineReader& r, const std::string& keyword) {
  if (keyword == "drivetrain") {
    m.name = r.word(1, "name");
    r.read_values(2, {});
  } else if (keyword == "inertia") {
    const std::string name = r.word(1, "name");
    r.read_values(2, {"J", "friction", "F", "c", "a1", "a2", "lambda", "Fs", "ws", "delta", "sigma0", "sigma1"});
    m.add_inertia(name, r.need("J"), read_friction(r));
  } else if (keyword == "coupling") {
    const std::string name = r.word(1, "name"), from = r.word(2, "first inertia"), to = r.word(3, "second inertia (or ground)");
    r.read_values(4, {"k", "c", "ratio", "backlash"});
    m.add_coupling(name, from, to, r.need("k"), r.get("c", 0), r.get("ratio", 1), r.get("backlash", 0));
  } else if (keyword == "motor") {
    const std::string name = r.word(1, "name"), inertia = r.word(2, "inertia");
    r.read_values(3, {"R", "Kt", "Ke", "L"});
    m.add_motor(name, inertia, r.need("R"), r.need("Kt"), r.need("Ke"), r.get("L", 0));
  } else if (keyword == "torque") {
    const std::string name = r.word(1, "name"), inertia = r.word(2, "inertia");
    r.read_values(3, {});
    m.add_torque_input(name, inertia);
  } else {
    r.fail("unknown element '" + keyword + "' (known: drivetrain, inertia, coupling, motor, torque)");
  }
}

}  // namespace

DrivetrainModel parse_drivetrain(const std::string& text, const std::string& source) {
  DrivetrainModel m;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;
    LineReader r(source, number, w);
    try {
      read_line(m, r, w[0]);
    } catch (const Error& e) {  // the model's own checks get the file and line in front
      const std::string what = e.what();
      if (what.rfind(source + ":", 0) == 0) throw;
      r.fail(what);
    }
  }
  if (m.inertias.empty()) throw ModelError(source + ": no inertia (a drivetrain needs at least one)");
  return m;
}

DrivetrainModel load_drivetrain(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ModelError("load_drivetrain: cannot open '" + path + "'");
  std::ostringstream text;
  text << f.rdbuf();
  return parse_drivetrain(text.str(), path);
}

}  // namespace flexdyn
