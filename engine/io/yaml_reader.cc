#include "engine/io/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>

namespace fps::engine {

int LineOf(const YAML::Mark& mark) { return mark.line >= 0 ? mark.line + 1 : 0; }

void ProblemSink::Add(const std::string& path, const YAML::Mark& mark, const std::string& message) {
  problems_.push_back(InputProblem{path, message, file_, LineOf(mark)});
}

int EditDistance(const std::string& a, const std::string& b) {
  // Levenshtein, case-insensitive: "ea_n" is one mistake away from "EA_N" in a user's eyes, not two.
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string ClosestWord(const std::string& word, const std::vector<std::string>& candidates) {
  constexpr int kMaxDistance = 2;  // beyond two edits a suggestion is more often wrong than helpful
  std::string best;
  int best_d = kMaxDistance + 1;
  for (const auto& c : candidates) {
    const int d = EditDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

bool TextToDouble(const std::string& text, double& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;  // from_chars rejects a leading '+', YAML users write it
  double v = 0.0;
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || b == e || !std::isfinite(v)) return false;
  out = v;
  return true;
}

namespace {
// A quoted scalar ("5") is a string in YAML; accepting it as a number would hide a mistake.
bool IsQuoted(const YAML::Node& n) { return n.Tag() == "!"; }
}  // namespace

bool ScalarToDouble(const YAML::Node& n, double& out, std::string& why) {
  if (n.IsScalar() && !IsQuoted(n) && TextToDouble(n.Scalar(), out)) return true;
  why = "expected a number, got " + Describe(n);
  return false;
}

bool ScalarToInt(const YAML::Node& n, int& out, std::string& why) {
  if (n.IsScalar() && !IsQuoted(n)) {
    const std::string& s = n.Scalar();
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;
    int v = 0;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec == std::errc() && p == e && b != e) {
      out = v;
      return true;
    }
  }
  why = "expected an integer, got " + Describe(n);
  return false;
}

bool ScalarToBool(const YAML::Node& n, bool& out, std::string& why) {
  if (n.IsScalar() && !IsQuoted(n)) {
    std::string s = n.Scalar();
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    // YAML 1.2 core schema booleans only: "yes"/"no"/"on" are the YAML 1.1 trap (the Norway problem).
    if (s == "true") { out = true; return true; }
    if (s == "false") { out = false; return true; }
  }
  why = "expected true or false, got " + Describe(n);
  return false;
}

bool ExpectSequence(ProblemSink& sink, const YAML::Node& node, const std::string& path) {
  if (node.IsSequence()) return true;
  if (node.IsDefined() && !node.IsNull()) sink.Add(path, node.Mark(), "expected a list, got " + Describe(node));
  return false;
}

MapReader::MapReader(ProblemSink& sink, const YAML::Node& node, std::string path)
    : sink_(sink), node_(node), path_(std::move(path)) {
  if (node_.IsMap()) {
    ok_ = true;
  } else if (!node_.IsDefined() || node_.IsNull()) {
    ok_ = false;  // reads nothing; required keys are still reported below
  } else {
    sink_.Add(path_, node_.Mark(), "expected a mapping (key: value lines), got " + Describe(node_));
  }
}

bool MapReader::Has(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  if (!ok_) return false;
  const YAML::Node& c = node_;  // const lookup: non-const operator[] would insert the key
  return c[key].IsDefined();
}

YAML::Node MapReader::Child(const std::string& key, Need need) {
  if (Has(key)) {
    const YAML::Node& c = node_;
    return c[key];
  }
  if (need == Need::kRequired) sink_.Add(PathOf(key), node_.Mark(), "required key missing");
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Mark MapReader::MarkOf(const std::string& key) {
  if (Has(key)) {
    const YAML::Node& c = node_;
    return c[key].Mark();
  }
  return node_.Mark();
}

template <class T, class Convert>
bool MapReader::ReadNumber(const std::string& key, T& out, Need need, const Range& range, Convert convert) {
  YAML::Node n = Child(key, need);
  if (!n.IsDefined()) return false;
  T v{};
  std::string why;
  if (!convert(n, v, why)) {
    sink_.Add(PathOf(key), n.Mark(), why);
    return false;
  }
  if (!range.Contains(v)) {
    sink_.Add(PathOf(key), n.Mark(), "must be " + range.text + ", got " + n.Scalar());
    return false;
  }
  out = v;
  return true;
}

bool MapReader::ReadDouble(const std::string& key, double& out, Need need, const Range& range) {
  return ReadNumber(key, out, need, range, ScalarToDouble);
}

bool MapReader::ReadInt(const std::string& key, int& out, Need need, const Range& range) {
  return ReadNumber(key, out, need, range, ScalarToInt);
}

bool MapReader::ReadBool(const std::string& key, bool& out, Need need) {
  YAML::Node n = Child(key, need);
  if (!n.IsDefined()) return false;
  std::string why;
  if (!ScalarToBool(n, out, why)) {
    sink_.Add(PathOf(key), n.Mark(), why);
    return false;
  }
  return true;
}

bool MapReader::ReadString(const std::string& key, std::string& out, Need need) {
  YAML::Node n = Child(key, need);
  if (!n.IsDefined()) return false;
  if (!n.IsScalar()) {
    sink_.Add(PathOf(key), n.Mark(), "expected a string, got " + Describe(n));
    return false;
  }
  out = n.Scalar();
  return true;
}

bool MapReader::ReadVec3(const std::string& key, Vec3& out, Need need) {
  YAML::Node n = Child(key, need);
  if (!n.IsDefined()) return false;
  if (!n.IsSequence() || n.size() != 3) {
    sink_.Add(PathOf(key), n.Mark(), "expected a list of 3 numbers [x, y, z], got " + Describe(n));
    return false;
  }
  Vec3 v;
  bool good = true;
  for (int i = 0; i < 3; ++i) {
    std::string why;
    if (!ScalarToDouble(n[i], v[i], why)) {
      sink_.Add(PathOf(key) + "[" + std::to_string(i) + "]", n[i].Mark(), why);
      good = false;
    }
  }
  if (good) out = v;
  return good;
}

void MapReader::Finish() {
  if (!ok_) return;
  std::map<std::string, int> seen;  // key -> line of first occurrence
  for (const auto& kv : node_) {
    const YAML::Node k = kv.first;  // a copy: yaml-cpp's it->first lives in a temporary proxy
    if (!k.IsScalar()) {
      sink_.Add(path_, k.Mark(), "keys must be plain words, got " + Describe(k));
      continue;
    }
    const std::string& name = k.Scalar();
    if (auto [pos, inserted] = seen.emplace(name, LineOf(k.Mark())); !inserted) {
      // yaml-cpp silently keeps the first of two equal keys; the user meant one of them.
      sink_.Add(PathOf(name), k.Mark(),
                "duplicate key (first given on line " + std::to_string(pos->second) + ")");
      continue;
    }
    if (std::find(known_.begin(), known_.end(), name) != known_.end()) continue;
    std::string msg = "unknown key '" + name + "'";
    std::string guess = ClosestWord(name, known_);
    if (!guess.empty()) {
      msg += "; did you mean '" + guess + "'?";
    } else {
      std::string all;
      for (const auto& w : known_) all += (all.empty() ? "" : ", ") + w;
      msg += "; known keys: " + all;
    }
    sink_.Add(PathOf(name), k.Mark(), msg);
  }
}

}  // namespace fps::engine
