#include "cell_model/config_reader.h"

#include <sodium.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

namespace cell_model
{

namespace
{

std::size_t editDistance(const std::string& a, const std::string& b)
{
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
  {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
    {
      const std::size_t up = row[j];
      row[j] = std::min({ row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1) });
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::vector<std::string> splitPath(const std::string& path)
{
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size())
  {
    const std::size_t slash = path.find('/', start);
    const std::size_t end = slash == std::string::npos ? path.size() : slash;
    parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

std::string hex(const unsigned char* bytes, std::size_t n)
{
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i)
  {
    s += digits[bytes[i] >> 4];
    s += digits[bytes[i] & 15];
  }
  return s;
}

}  // namespace

bool Range::contains(double v) const
{
  if (std::isnan(v))
    return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Range::str() const
{
  auto bound = [](double v) { return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : ConfigReader::str(v); };
  return std::string(lo_open ? "(" : "[") + bound(lo) + ", " + bound(hi) + (hi_open ? ")" : "]");
}

ConfigReader::ConfigReader(YAML::Node params, std::string source) : params_(std::move(params)), source_(std::move(source))
{
  if (params_ && !params_.IsNull() && !params_.IsMap())
    throw ConfigError(source_ + ": the parameters must be a map of keys");
}

std::string ConfigReader::str(double v)
{
  char buf[40];
  // The shortest of %.15g and %.17g that reads back equal: 0.05 stays 0.05.
  std::snprintf(buf, sizeof(buf), "%.15g", v);
  if (std::strtod(buf, nullptr) != v)
    std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

YAML::Node ConfigReader::find(const std::string& path) const
{
  if (!params_ || !params_.IsMap())
    return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node node;
  node.reset(params_);  // reset(), never operator=: that would overwrite the node it refers to
  for (const std::string& part : splitPath(path))
  {
    if (!node.IsMap())
      return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node next;
    bool found = false;
    for (const auto& kv : node)
      if (kv.first.as<std::string>() == part)
      {
        next.reset(kv.second);
        found = true;
        break;
      }
    if (!found)
      return YAML::Node(YAML::NodeType::Undefined);
    node.reset(next);
  }
  return node;
}

void ConfigReader::fail(const std::string& path, const std::string& why) const
{
  throw ConfigError(source_ + ": parameter ~" + path + " " + why);
}

std::vector<std::string> ConfigReader::keys(const std::string& path) const
{
  const YAML::Node n = find(path);
  std::vector<std::string> out;
  if (!n)
    return out;
  if (!n.IsMap())
    fail(path, "must be a map of keys");
  for (const auto& kv : n)
    out.push_back(kv.first.as<std::string>());
  return out;
}

void ConfigReader::getNonEmpty(const std::string& path, std::string& value)
{
  get(path, value);
  if (value.empty())
    fail(path, "must not be empty");
}

void ConfigReader::check(bool ok, const std::string& why) const
{
  if (!ok)
    throw ConfigError(source_ + ": " + why);
}

void ConfigReader::finish() const
{
  if (!params_ || !params_.IsMap())
    return;
  std::set<std::string> known(read_);
  known.insert(allowed_.begin(), allowed_.end());
  std::set<std::string> candidates(known);  // for the hint: the known keys and their sections
  for (const std::string& k : known)
    for (std::size_t slash = k.find('/'); slash != std::string::npos; slash = k.find('/', slash + 1))
      candidates.insert(k.substr(0, slash));
  auto covered = [&](const std::string& path) {
    // The key itself, or a parent subtree allowed as a whole.
    for (std::string p = path;;)
    {
      if (allowed_.count(p))
        return true;
      const std::size_t slash = p.rfind('/');
      if (slash == std::string::npos)
        return false;
      p = p.substr(0, slash);
    }
  };
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node, const std::string& prefix) {
    for (const auto& kv : node)
    {
      const std::string path = prefix.empty() ? kv.first.as<std::string>() : prefix + "/" + kv.first.as<std::string>();
      if (covered(path) || read_.count(path))
        continue;  // a value read (or a subtree allowed) as a whole
      if (kv.second.IsMap())
      {
        // Descend only where some key below is known: otherwise the map itself is unknown.
        const bool parent = std::any_of(known.begin(), known.end(), [&](const std::string& k) {
          return k.compare(0, path.size() + 1, path + "/") == 0;
        });
        if (parent)
        {
          walk(kv.second, path);
          continue;
        }
      }
      std::string hint;
      std::size_t best = 4;  // suggest only near misses
      for (const std::string& k : candidates)
      {
        const std::size_t d = editDistance(path, k);
        if (d < best)
        {
          best = d;
          hint = k;
        }
      }
      throw ConfigError(source_ + ": unknown parameter ~" + path + (hint.empty() ? "" : " (did you mean ~" + hint + "?)"));
    }
  };
  walk(params_, "");
}

std::string ConfigReader::effectiveText() const
{
  std::string s;
  for (const auto& kv : effective_)
    s += kv.first + ": " + kv.second + "\n";
  return s;
}

std::string ConfigReader::digest(const std::string& text)
{
  if (sodium_init() < 0)
    throw std::runtime_error("libsodium failed to initialise");
  unsigned char out[16];
  crypto_generichash(out, sizeof(out), reinterpret_cast<const unsigned char*>(text.data()), text.size(), nullptr, 0);
  return hex(out, sizeof(out));
}

std::string ConfigReader::hash() const { return digest(effectiveText()); }

std::string ConfigReader::hash(const std::vector<std::string>& prefixes) const
{
  std::string s;
  for (const auto& kv : effective_)
    if (std::any_of(prefixes.begin(), prefixes.end(), [&](const std::string& p) { return kv.first.compare(0, p.size(), p) == 0; }))
      s += kv.first + ": " + kv.second + "\n";
  return digest(s);
}

YAML::Node loadConfigFile(const std::string& path)
{
  try
  {
    return YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw ConfigError(path + ": " + e.what());
  }
}

}  // namespace cell_model
