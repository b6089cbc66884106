// Archives that walk the Serialize() functions of the configuration structs:
// YamlLoader reads a YAML mapping with strict checks, YamlSaver writes one.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mstep/config.h"

namespace mstep {

class YamlLoader {
 public:
  // node must be a mapping (or null: nothing given, every default kept).
  // keys: every dotted key the root type has (KeyIndex<T>()), for the
  // suggestion an unknown key's error makes; may be null.
  YamlLoader(YAML::Node node, std::string file, std::string prefix = "",
             const std::vector<std::string>* keys = nullptr)
      : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)), keys_(keys) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      Fail(prefix_.empty() ? "(top level)" : prefix_, "expected a mapping");
  }

  bool Has(const char* key) const {
    return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
  }

  void Visit(const char* key, double* value, Bound bound = Bound::kAny) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    *value = ToNumber(n, key);
    CheckBound(*value, bound, key);
  }
  void Visit(const char* key, int* value, Bound bound = Bound::kAny) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    double v = ToNumber(n, key);
    if (v != std::floor(v)) Fail(key, "expected an integer, got " + n.Scalar());
    CheckBound(v, bound, key);
    *value = static_cast<int>(v);
  }
  void Visit(const char* key, bool* value) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    bool ok = n.IsScalar();
    if (ok) {
      const std::string& s = n.Scalar();
      if (s == "true")
        *value = true;
      else if (s == "false")
        *value = false;
      else
        ok = false;
    }
    if (!ok) Fail(key, "expected true or false, got " + Text(n));
  }
  void Visit(const char* key, std::string* value) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (!n.IsScalar()) Fail(key, "expected a string, got " + Text(n));
    *value = n.Scalar();
  }
  void Visit(const char* key, Priority* value) {
    VisitChoice(key, value, Priority::kLinear, Priority::kAngular, PriorityName);
  }
  void Visit(const char* key, StepIndicator* value) {
    VisitChoice(key, value, StepIndicator::kDesiredCop, StepIndicator::kCapturePoint,
                StepIndicatorName);
  }
  void Visit(const char* key, SwingTiming* value) {
    VisitChoice(key, value, SwingTiming::kReactive, SwingTiming::kTimed, SwingTimingName);
  }
  template <int N>
  void Visit(const char* key, Eigen::Matrix<double, N, 1>* value, Bound bound = Bound::kAny) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (!n.IsSequence() || n.size() != N)
      Fail(key, "expected a list of " + std::to_string(N) + " numbers, got " + Text(n));
    for (int i = 0; i < N; ++i) {
      (*value)[i] = ToNumber(n[i], key);
      CheckBound((*value)[i], bound, key);
    }
  }
  void Visit(const char* key, std::vector<std::string>* value) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (!n.IsSequence()) Fail(key, "expected a list of names, got " + Text(n));
    value->clear();
    for (const auto& e : n) {
      if (!e.IsScalar()) Fail(key, "expected a list of names");
      value->push_back(e.Scalar());
    }
  }
  void Visit(const char* key, std::vector<double>* value) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (!n.IsSequence()) Fail(key, "expected a list of numbers, got " + Text(n));
    value->clear();
    for (const auto& e : n) value->push_back(ToNumber(e, key));
  }
  // A nested struct with its own Serialize().
  template <class T>
  auto Visit(const char* key, T* value)
      -> decltype(Serialize(static_cast<YamlLoader*>(nullptr), value)) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    YamlLoader child(n, file_, Key(key), keys_);
    Serialize(&child, value);
    child.Finish();
  }
  // A list of structs, each with its own Serialize().
  template <class T>
  void Visit(const char* key, std::vector<T>* value) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (!n.IsSequence()) Fail(key, "expected a list, got " + Text(n));
    value->clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      T item;
      YamlLoader child(n[i], file_, Key(key) + "[" + std::to_string(i) + "]", keys_);
      if (!n[i].IsMap()) child.Fail("", "expected a mapping");
      Serialize(&child, &item);
      child.Finish();
      value->push_back(item);
    }
  }

  // Every key of the mapping must have been visited.
  void Finish() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) Fail("", "expected keys that are names, got " + Text(kv.first));
      const std::string k = kv.first.Scalar();
      if (!seen_.count(k)) Fail(k, "unknown key" + Suggestion(k));
    }
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    std::string where = key.empty() ? prefix_ : Key(key);
    throw Error(file_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

 private:
  // A setting that is one of two names, as `name` spells them.
  template <class E>
  void VisitChoice(const char* key, E* value, E a, E b, const char* (*name)(E)) {
    YAML::Node n;
    if (!Take(key, &n)) return;
    if (n.IsScalar() && n.Scalar() == name(a))
      *value = a;
    else if (n.IsScalar() && n.Scalar() == name(b))
      *value = b;
    else
      Fail(key, std::string("expected ") + name(a) + " or " + name(b) + ", got " + Text(n));
  }
  // Marks key as known; false if it is absent or null (the default stays).
  bool Take(const char* key, YAML::Node* out) {
    seen_.insert(key);
    if (!node_.IsMap()) return false;
    YAML::Node n = node_[key];
    if (!n.IsDefined() || n.IsNull()) return false;
    *out = n;
    return true;
  }
  // "; did you mean K?" for an unknown key: a known key of the same name in
  // another section (tasks.swing_kp for stepping.swing_kp), else the known
  // key of this mapping nearest in spelling, within a few letters.
  std::string Suggestion(const std::string& key) const {
    if (keys_ != nullptr) {
      for (const std::string& known : *keys_) {
        const std::size_t dot = known.rfind('.');
        const std::string name = dot == std::string::npos ? known : known.substr(dot + 1);
        if (name == key && known != Key(key)) return "; did you mean " + known + "?";
      }
    }
    const std::string best = NearestWord(key, {seen_.begin(), seen_.end()});
    return best.empty() ? "" : "; did you mean " + Key(best) + "?";
  }
  std::string Key(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  static std::string Text(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }
  double ToNumber(const YAML::Node& n, const char* key) const {
    if (!n.IsScalar()) Fail(key, "expected a number, got " + Text(n));
    const std::string& s = n.Scalar();
    // strtod, not stod: a number too small for a normal double (underflow)
    // is still that number, rounded; only one too large is refused below.
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    std::size_t used = static_cast<std::size_t>(end - s.c_str());
    if (errno == ERANGE && std::isinf(v)) used = s.size();  // caught as not finite
    if (used == 0 || used != s.size()) {
      // YAML's own spellings (.nan, .inf) parse, but are not finite.
      if (YAML::convert<double>::decode(n, v) && !std::isfinite(v))
        Fail(key, "expected a finite number, got '" + s + "'");
      Fail(key, "expected a number, got '" + s + "'");
    }
    if (!std::isfinite(v)) Fail(key, "expected a finite number, got '" + s + "'");
    return v;
  }
  void CheckBound(double v, Bound bound, const char* key) const {
    switch (bound) {
      case Bound::kAny:
        return;
      case Bound::kNonNegative:
        if (v < 0) Fail(key, "expected a number >= 0, got " + Num(v));
        return;
      case Bound::kPositive:
        if (v <= 0) Fail(key, "expected a number > 0, got " + Num(v));
        return;
      case Bound::kUnit:
        if (v < 0 || v > 1) Fail(key, "expected a number in [0, 1], got " + Num(v));
        return;
    }
  }
  static std::string Num(double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> seen_;
  const std::vector<std::string>* keys_ = nullptr;
};

// Lists the dotted keys a type's Serialize() visits (a list's elements not
// descended into).
class KeyLister {
 public:
  explicit KeyLister(std::vector<std::string>* keys, std::string prefix = "")
      : keys_(keys), prefix_(std::move(prefix)) {}
  template <class T>
  void Visit(const char* key, T* value, Bound = Bound::kAny) {
    const std::string dotted = prefix_.empty() ? key : prefix_ + "." + key;
    keys_->push_back(dotted);
    Descend(dotted, value);
  }

 private:
  template <class T>
  auto Descend(const std::string& dotted, T* value)
      -> decltype(Serialize(static_cast<KeyLister*>(nullptr), value)) {
    KeyLister child(keys_, dotted);
    Serialize(&child, value);
  }
  void Descend(const std::string&, const void*) {}

  std::vector<std::string>* keys_;
  std::string prefix_;
};

template <class T>
const std::vector<std::string>& KeyIndex() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    KeyLister lister(&k);
    T value;
    Serialize(&lister, &value);
    return k;
  }();
  return keys;
}

class YamlSaver {
 public:
  explicit YamlSaver(YAML::Emitter* out) : out_(out) {}

  template <class T>
  void Visit(const char* key, const T* value, Bound = Bound::kAny) {
    *out_ << YAML::Key << key << YAML::Value;
    Write(*value);
  }
  template <class T>
  void Visit(const char* key, T* value, Bound b = Bound::kAny) {
    Visit(key, static_cast<const T*>(value), b);
  }

 private:
  // The shortest text that reads back as the same double: a saved file is
  // exactly what ran.
  void Write(double v) { *out_ << fmt::format("{}", v); }
  void Write(int v) { *out_ << v; }
  void Write(bool v) { *out_ << v; }
  void Write(const std::string& v) { *out_ << v; }
  void Write(Priority p) { *out_ << PriorityName(p); }
  void Write(StepIndicator i) { *out_ << StepIndicatorName(i); }
  void Write(SwingTiming t) { *out_ << SwingTimingName(t); }
  template <int N>
  void Write(const Eigen::Matrix<double, N, 1>& v) {
    *out_ << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < N; ++i) *out_ << fmt::format("{}", v[i]);
    *out_ << YAML::EndSeq;
  }
  void Write(const std::vector<std::string>& v) { *out_ << YAML::Flow << v; }
  template <class T>
  auto Write(const T& v)
      -> decltype(Serialize(static_cast<YamlSaver*>(nullptr), const_cast<T*>(&v))) {
    *out_ << YAML::BeginMap;
    Serialize(this, const_cast<T*>(&v));
    *out_ << YAML::EndMap;
  }
  template <class T>
  void Write(const std::vector<T>& v) {
    *out_ << YAML::BeginSeq;
    for (const auto& e : v) Write(e);
    *out_ << YAML::EndSeq;
  }

  YAML::Emitter* out_;
};

// Runs f, turning any error of yaml-cpp's (a node of an unexpected kind deep
// in a bad file) into an Error naming the file.
template <class F>
auto WithYamlErrors(const std::string& file, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const YAML::Exception& e) {
    throw Error(file + ": not valid YAML: " + e.msg);
  }
}

// A T from a YAML node, strictly: every key known, every value checked; any
// error an Error naming the file.
template <class T>
T LoadStrict(const YAML::Node& node, const std::string& file) {
  return WithYamlErrors(file, [&] {
    YamlLoader loader(node, file, "", &KeyIndex<T>());
    T value;
    Serialize(&loader, &value);
    loader.Finish();
    return value;
  });
}

// A mapping, at any depth of `node`, that gives a key twice is an error:
// YAML's parser keeps both, and a lookup would read the first and drop the
// other without a word.
inline void RequireUniqueKeys(const YAML::Node& node, const std::string& path,
                              const std::string& prefix = "") {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      RequireUniqueKeys(node[i], path, prefix + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  std::set<std::string> keys;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;
    const std::string key = kv.first.Scalar(), where = prefix.empty() ? key : prefix + "." + key;
    if (!keys.insert(key).second)
      throw Error(path + ": line " + std::to_string(kv.first.Mark().line + 1) + ": " + where +
                  ": given twice (a mapping takes each key once: merge the two)");
    RequireUniqueKeys(kv.second, path, where);
  }
}

// Loads a YAML file, turning parse errors into one-line Errors.
inline YAML::Node LoadYamlFile(const std::string& path) {
  YAML::Node root;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(path + ": expected a file, got a folder");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path + ": " + CannotOpen(path));
  } catch (const YAML::ParserException& e) {
    throw Error(path + ": line " + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  RequireUniqueKeys(root, path);
  return root;
}

// A mapping of the gains file's dotted keys to values (a description's
// `controller:`, a scenario's `gains:`) as (key, YAML value) pairs, each
// checked as the gains file's are; errors name `where` ("FILE: gains") and
// show `key: value` as an example.
inline std::vector<std::pair<std::string, std::string>> GainsOf(const YAML::Node& map,
                                                                const std::string& where,
                                                                const std::string& key,
                                                                const std::string& value) {
  if (!map.IsMap())
    throw Error(where + ": expected a mapping of gains, e.g. {" + key + ": " + value + "}");
  std::vector<std::pair<std::string, std::string>> gains;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar())
      throw Error(where + ": expected dotted keys of the gains file, e.g. " + key);
    YAML::Emitter out;
    out << YAML::Flow << kv.second;
    gains.emplace_back(kv.first.as<std::string>(), out.c_str());
  }
  WithOverrides(ControllerConfig{}, gains, where);  // known keys, valid values
  return gains;
}

}  // namespace mstep
