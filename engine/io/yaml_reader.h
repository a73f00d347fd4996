#pragma once
// Checked reading of YAML mappings. Every problem (missing key, unknown key, wrong type, value out of
// range) is appended to a shared list instead of thrown, so one pass over a file reports everything
// that is wrong with it. The keys a MapReader is asked for are, by construction, the known keys: any
// other key in the mapping is an error, with a "did you mean" hint from the asked-for keys.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/core/error.h"
#include "engine/core/types.h"

namespace fps::engine {

// Collects InputProblems for one file.
class ProblemSink {
 public:
  explicit ProblemSink(std::string file) : file_(std::move(file)) {}

  // mark: yaml-cpp's 0-based mark; reported 1-based (0 when the mark is unknown).
  void Add(const std::string& path, const YAML::Mark& mark, const std::string& message);
  void Add(InputProblem problem) { problems_.push_back(std::move(problem)); }

  const std::string& file() const { return file_; }
  const std::vector<InputProblem>& problems() const { return problems_; }
  std::vector<InputProblem>& problems() { return problems_; }
  bool empty() const { return problems_.empty(); }

 private:
  std::string file_;
  std::vector<InputProblem> problems_;
};

int LineOf(const YAML::Mark& mark);  // 1-based, 0 unknown

// Allowed interval of a number. The text form is what the user reads: "> 0", "in [-1/3, 0]".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  std::string text;  // empty: any finite value

  bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  static Range Any() { return {}; }
  static Range Positive() { return {0.0, kInf(), true, false, "> 0"}; }
  static Range NonNegative() { return {0.0, kInf(), false, false, ">= 0"}; }
  static Range Closed(double lo, double hi, std::string text) {
    return {lo, hi, false, false, std::move(text)};
  }
  static Range AtLeast(double lo, std::string text) { return {lo, kInf(), false, false, std::move(text)}; }
  static Range AtMost(double hi, std::string text) { return {-kInf(), hi, false, false, std::move(text)}; }

 private:
  static constexpr double kInf() { return std::numeric_limits<double>::infinity(); }
};

enum class Need { kOptional, kRequired };

// "did you mean" helper: the candidate closest to word by edit distance, if that distance is <= 2.
std::string ClosestWord(const std::string& word, const std::vector<std::string>& candidates);
int EditDistance(const std::string& a, const std::string& b);

// Reads the keys of one mapping. Read* methods return true when the key was present and valid (out is
// then written); otherwise out keeps its default, and a problem was recorded when one applies.
// Call Finish() after the last Read*/Child: it reports unknown and duplicate keys.
class MapReader {
 public:
  // Reports "expected a mapping" when node is neither a map nor null/absent (a null node reads as an
  // empty mapping so `seabed:` with nothing under it means "all defaults").
  MapReader(ProblemSink& sink, const YAML::Node& node, std::string path);

  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  YAML::Mark mark() const { return node_.Mark(); }
  ProblemSink& sink() { return sink_; }

  std::string PathOf(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool Has(const std::string& key);  // also marks the key as known
  // The value node for key (undefined node when absent; "required key missing" when need says so).
  YAML::Node Child(const std::string& key, Need need = Need::kOptional);
  YAML::Mark MarkOf(const std::string& key);  // mark of the value, or of the mapping when absent

  bool ReadDouble(const std::string& key, double& out, Need need = Need::kOptional,
                  const Range& range = Range::Any());
  bool ReadInt(const std::string& key, int& out, Need need = Need::kOptional,
               const Range& range = Range::Any());
  bool ReadBool(const std::string& key, bool& out, Need need = Need::kOptional);
  bool ReadString(const std::string& key, std::string& out, Need need = Need::kOptional);
  bool ReadVec3(const std::string& key, Vec3& out, Need need = Need::kOptional);
  // One of a fixed set of words, e.g. stretching: vertical|wheeler|extrapolation.
  template <class E>
  bool ReadChoice(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& choices,
                  Need need = Need::kOptional);

  void Finish();

 private:
  // Reads a number with convert (ScalarToDouble / ScalarToInt) and checks it against range.
  template <class T, class Convert>
  bool ReadNumber(const std::string& key, T& out, Need need, const Range& range, Convert convert);

  ProblemSink& sink_;
  YAML::Node node_;
  std::string path_;
  bool ok_ = false;
  std::vector<std::string> known_;
};

// Scalar conversions with the messages the loader reports ("expected a number, got 'abc'").
// Each returns false and fills why on failure.
bool ScalarToDouble(const YAML::Node& n, double& out, std::string& why);
bool ScalarToInt(const YAML::Node& n, int& out, std::string& why);
bool ScalarToBool(const YAML::Node& n, bool& out, std::string& why);
bool TextToDouble(const std::string& text, double& out);  // whole text must be a finite number

std::string Describe(const YAML::Node& n);  // "'abc'", "a list", "a mapping", "nothing"

// Records a problem unless node is a sequence (null counts as an empty list). Returns true for a list.
bool ExpectSequence(ProblemSink& sink, const YAML::Node& node, const std::string& path);

template <class E>
bool MapReader::ReadChoice(const std::string& key, E& out,
                           const std::vector<std::pair<std::string, E>>& choices, Need need) {
  YAML::Node n = Child(key, need);
  if (!n.IsDefined()) return false;
  std::string words;
  for (const auto& [word, value] : choices) {
    if (n.IsScalar() && n.Scalar() == word) {
      out = value;
      return true;
    }
    words += (words.empty() ? "" : ", ") + word;
  }
  std::string msg = "must be one of " + words + ", got " + Describe(n);
  if (n.IsScalar()) {
    std::vector<std::string> names;
    for (const auto& c : choices) names.push_back(c.first);
    std::string guess = ClosestWord(n.Scalar(), names);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
  }
  sink_.Add(PathOf(key), n.Mark(), msg);
  return false;
}

}  // namespace fps::engine
