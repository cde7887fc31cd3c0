// The text stream under the model archives (io/model_archive.hpp): numbers as tokens separated by
// spaces (doubles with 17 significant digits, which read back bit for bit, and inf and nan),
// strings as <length>:<bytes>, matrices entry by entry in column order. Reading names the archive
// and the field it was reading when the text ends early or holds something else.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexdyn/exception.hpp"

namespace flexdyn {
namespace detail {

class ArchiveWriter {
 public:
  ArchiveWriter(const std::string& kind, int version) {
    put(kind);
    put(version);
  }
  void put(double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g ", x);
    out_ += buf;
  }
  void put(int x) { out_ += std::to_string(x) + ' '; }
  void put(bool x) { put(x ? 1 : 0); }
  void put(const std::string& s) {
    out_ += std::to_string(s.size()) + ':' + s + ' ';
  }
  template <typename Derived>
  void put(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) put(static_cast<double>(m(r, c)));
  }
  void put_vector(const Eigen::VectorXd& v) {
    put(static_cast<int>(v.size()));
    put(v);
  }
  void put_strings(const std::vector<std::string>& v) {
    put(static_cast<int>(v.size()));
    for (const auto& s : v) put(s);
  }
  const std::string& text() const { return out_; }

 private:
  std::string out_;
};

class ArchiveReader {
 public:
  /// Checks the kind and version the text starts with.
  ArchiveReader(const std::string& text, const std::string& kind, int version) : text_(text), kind_(kind) {
    field_ = "its kind";
    const std::string k = get_string();
    if (k != kind)
      throw ArgumentError(kind + " archive: the text holds a '" + k + "' archive, not a '" + kind + "' one");
    field_ = "its version";
    const int v = get_int();
    if (v != version)
      throw ArgumentError(kind + " archive: version " + std::to_string(v) + " is not this flexdyn's version " +
                          std::to_string(version) + " (written by another flexdyn)");
  }
  /// Names the field the next reads belong to (for the errors).
  ArchiveReader& field(const std::string& f) {
    field_ = f;
    return *this;
  }
  double get_double() {
    const std::string t = token();
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) fail("a number", t);
    return x;
  }
  int get_int() {
    const std::string t = token();
    char* end = nullptr;
    const long x = std::strtol(t.c_str(), &end, 10);
    if (end != t.c_str() + t.size() || x < -(1L << 30) || x > (1L << 30)) fail("an integer", t);
    return static_cast<int>(x);
  }
  /// An integer in [lo, hi] (a count or an enumerator).
  int get_int(int lo, int hi) {
    const int x = get_int();
    if (x < lo || x > hi)
      fail("an integer in " + std::to_string(lo) + ".." + std::to_string(hi), std::to_string(x));
    return x;
  }
  bool get_bool() { return get_int(0, 1) == 1; }
  std::string get_string() {
    skip_spaces();
    const std::size_t colon = text_.find(':', pos_);
    if (colon == std::string::npos) fail("a string", "the end of the text");
    const std::string len = text_.substr(pos_, colon - pos_);
    char* end = nullptr;
    const unsigned long n = std::strtoul(len.c_str(), &end, 10);
    if (len.empty() || end != len.c_str() + len.size() || colon + 1 + n > text_.size()) fail("a string", len);
    std::string s = text_.substr(colon + 1, n);
    pos_ = colon + 1 + n;
    return s;
  }
  template <typename Derived>
  void get(Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, c) = get_double();
  }
  template <int R, int C>
  Eigen::Matrix<double, R, C> get_fixed() {
    Eigen::Matrix<double, R, C> m;
    get(m);
    return m;
  }
  Eigen::VectorXd get_vector() {
    Eigen::VectorXd v(get_int(0, 1 << 24));
    get(v);
    return v;
  }
  std::vector<std::string> get_strings() {
    std::vector<std::string> v(static_cast<std::size_t>(get_int(0, 1 << 24)));
    for (auto& s : v) s = get_string();
    return v;
  }
  /// ArgumentError if anything but spaces follows.
  void finish() {
    skip_spaces();
    if (pos_ != text_.size()) fail("the end of the text", text_.substr(pos_, 20));
  }

 private:
  const std::string& text_;
  std::string kind_, field_;
  std::size_t pos_ = 0;

  void skip_spaces() {
    while (pos_ < text_.size() && text_[pos_] == ' ') ++pos_;
  }
  std::string token() {
    skip_spaces();
    const std::size_t end = text_.find(' ', pos_);
    if (pos_ >= text_.size()) fail("a value", "the end of the text");
    std::string t = text_.substr(pos_, end == std::string::npos ? std::string::npos : end - pos_);
    pos_ = end == std::string::npos ? text_.size() : end;
    return t;
  }
  [[noreturn]] void fail(const std::string& expected, const std::string& got) const {
    throw ArgumentError(kind_ + " archive: expected " + expected + " in " + field_ + ", found '" + got +
                        "' (the text is truncated or not a flexdyn archive)");
  }
};

}  // namespace detail
}  // namespace flexdyn
