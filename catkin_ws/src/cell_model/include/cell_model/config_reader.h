// One strict reader for every nodelet's parameters (a private namespace as a YAML tree, whether it
// came from a rosparam-loaded file or from <param> tags): each key is read with its type and range,
// cross-couplings are checked by the caller through check(), and finish() refuses every key nobody
// read or allowed, naming it (and the nearest known key). What was read, defaults included, is the
// effective configuration; its hash identifies it in safety/state, /diagnostics, replays and audits,
// like a safety scanner's configuration checksum. ROS-free: the nodelets hand it their parameters.
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cell_model
{

/// A configuration that must not start: the message names the source and the key.
class ConfigError : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/// An interval for ConfigReader::get; open ends by default are closed: [lo, hi].
struct Range
{
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range closed(double lo, double hi) { return { lo, hi, false, false }; }
  static Range open(double lo, double hi) { return { lo, hi, true, true }; }
  static Range leftOpen(double lo, double hi) { return { lo, hi, true, false }; }   ///< (lo, hi]
  static Range rightOpen(double lo, double hi) { return { lo, hi, false, true }; }  ///< [lo, hi)
  static Range positive() { return leftOpen(0.0, std::numeric_limits<double>::infinity()); }
  static Range nonNegative() { return closed(0.0, std::numeric_limits<double>::infinity()); }

  bool contains(double v) const;
  std::string str() const;  ///< "(0, 1]"
};

class ConfigReader
{
public:
  /// `params`: a map (a null node is an empty configuration); `source`: who reads it, for the
  /// messages ("/distance_fusion").
  ConfigReader(YAML::Node params, std::string source);

  /// Reads the key `path` ("separation/human_speed_mps") into `value` when present, keeping the
  /// default otherwise; either way the value in force enters the effective configuration.
  /// Throws ConfigError on a wrong type (or a value outside `range` for numbers).
  template <typename T>
  void get(const std::string& path, T& value)
  {
    readValue(path, value);
    record(path, value);
  }
  template <typename T>
  void get(const std::string& path, T& value, const Range& range)
  {
    static_assert(std::is_arithmetic<T>::value, "a range needs a number");
    readValue(path, value);
    if (!range.contains(static_cast<double>(value)))
      fail(path, "must be in " + range.str() + ", is " + str(value));
    record(path, value);
  }
  /// As get(), but the key must be present.
  template <typename T>
  void require(const std::string& path, T& value)
  {
    if (!find(path))
      fail(path, "is required");
    get(path, value);
  }
  /// A non-empty string.
  void getNonEmpty(const std::string& path, std::string& value);

  /// The keys of the map at `path` (empty when absent); throws ConfigError when it is not a map.
  /// Read each child with get() (path + "/" + key) to make it known.
  std::vector<std::string> keys(const std::string& path) const;

  /// True when the key is present.
  bool has(const std::string& path) const { return static_cast<bool>(find(path)); }

  /// A key (or a whole subtree) this reader leaves to someone else: no error, not in the effective
  /// configuration (e.g. diagnostic_updater's ~diagnostic_period).
  void allow(const std::string& path) { allowed_.insert(path); }

  /// A cross-coupling: throws ConfigError "<source>: <why>" unless ok.
  void check(bool ok, const std::string& why) const;

  /// Throws ConfigError naming the first key that was neither read nor allowed (with the nearest
  /// known key as a hint), or whose parent was read as a value.
  void finish() const;

  /// The effective configuration, "key: value" sorted by key (defaults included).
  const std::map<std::string, std::string>& effective() const { return effective_; }
  /// "key: value" lines of effective(), for the log.
  std::string effectiveText() const;
  /// A 32-hex-digit digest (BLAKE2b through libsodium) of the effective configuration: equal
  /// configurations, however written (defaults spelt out or not, ints for doubles), give equal
  /// hashes.
  std::string hash() const;
  /// The digest of `effective` entries whose key starts with one of `prefixes` (a sub-configuration's).
  std::string hash(const std::vector<std::string>& prefixes) const;

  const std::string& source() const { return source_; }

  /// For messages and the effective configuration: numbers written so that they read back equal.
  static std::string str(double v);
  static std::string str(float v) { return str(static_cast<double>(v)); }
  static std::string str(int v) { return std::to_string(v); }
  static std::string str(bool v) { return v ? "true" : "false"; }
  static std::string str(const std::string& v) { return v; }
  template <typename T>
  static std::string str(const std::vector<T>& v)
  {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
      s += (i ? ", " : "") + str(v[i]);
    return s + "]";
  }

  /// A digest of arbitrary text (the same function as hash()).
  static std::string digest(const std::string& text);

private:
  YAML::Node find(const std::string& path) const;
  [[noreturn]] void fail(const std::string& path, const std::string& why) const;

  template <typename T>
  void readValue(const std::string& path, T& value)
  {
    read_.insert(path);
    const YAML::Node n = find(path);
    if (!n)
      return;
    if (n.IsMap() || (n.IsSequence() && !isVector<T>::value) || n.IsNull())
      fail(path, "wrong type (expected " + typeName<T>() + ")");
    try
    {
      value = n.as<T>();
    }
    catch (const YAML::Exception&)
    {
      fail(path, "wrong type (expected " + typeName<T>() + ", is '" + YAML::Dump(n) + "')");
    }
  }
  template <typename T>
  void record(const std::string& path, const T& value)
  {
    effective_[path] = str(value);
  }

  template <typename T>
  struct isVector : std::false_type
  {
  };
  template <typename T>
  struct isVector<std::vector<T>> : std::true_type
  {
  };
  template <typename T>
  static std::string typeName()
  {
    if (std::is_same<T, bool>::value)
      return "true or false";
    if (std::is_integral<T>::value)
      return "an integer";
    if (std::is_floating_point<T>::value)
      return "a number";
    if (std::is_same<T, std::string>::value)
      return "a string";
    return "a list";
  }

  YAML::Node params_;
  std::string source_;
  std::set<std::string> read_, allowed_;
  std::map<std::string, std::string> effective_;
};

/// Reads a YAML file as a configuration tree; throws ConfigError naming the file on a syntax error.
YAML::Node loadConfigFile(const std::string& path);

}  // namespace cell_model
