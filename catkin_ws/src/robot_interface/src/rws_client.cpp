#include "robot_interface/rws_client.h"

#include <httplib.h>

#include <chrono>
#include <stdexcept>

namespace robot_interface
{
namespace
{

double msSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string describe(httplib::Error e)
{
  return "no answer from the controller (" + httplib::to_string(e) + ")";
}

void setTimeout(httplib::Client& c, double connect_s, double read_s)
{
  auto us = [](double s) { return std::chrono::microseconds(static_cast<long long>(s * 1e6)); };
  c.set_connection_timeout(us(connect_s));
  c.set_read_timeout(us(read_s));
  c.set_write_timeout(us(read_s));
}

std::vector<std::string> setCookies(const httplib::Headers& headers)
{
  std::vector<std::string> v;
  auto range = headers.equal_range("Set-Cookie");
  for (auto it = range.first; it != range.second; ++it)
    v.push_back(it->second);
  return v;
}

}  // namespace

void RwsConfig::validate() const
{
  if (host.empty())
    throw std::invalid_argument("host must not be empty");
  if (port < 1 || port > 65535)
    throw std::invalid_argument("port must be in [1, 65535], not " + std::to_string(port));
  if (user.empty())
    throw std::invalid_argument("user must not be empty");
  if (!(connect_timeout_s > 0.0 && connect_timeout_s <= 10.0))
    throw std::invalid_argument("connect_timeout_s must be in (0, 10]");
  if (!(read_timeout_s > 0.0 && read_timeout_s <= 30.0))
    throw std::invalid_argument("read_timeout_s must be in (0, 30]");
}

std::string rwsSpan(const std::string& body, const std::string& name)
{
  const std::string open = "<span class=\"" + name + "\">";
  const auto start = body.find(open);
  if (start == std::string::npos)
    return "";
  const auto from = start + open.size();
  const auto end = body.find("</span>", from);
  return end == std::string::npos ? "" : body.substr(from, end - from);
}

RwsClient::RwsClient(const RwsConfig& config) : config_(config)
{
  config_.validate();
  http_ = std::make_unique<httplib::Client>(config_.host, config_.port);
  http_->set_digest_auth(config_.user.c_str(), config_.password.c_str());
  http_->set_keep_alive(true);
  setTimeout(*http_, config_.connect_timeout_s, config_.read_timeout_s);
}

RwsClient::~RwsClient() = default;

void RwsClient::keepCookies(const std::vector<std::string>& set_cookie_values)
{
  for (const std::string& v : set_cookie_values)
  {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0)
      continue;
    const auto end = v.find(';', eq);
    cookies_[v.substr(0, eq)] = v.substr(eq + 1, end == std::string::npos ? std::string::npos : end - eq - 1);
  }
}

std::string RwsClient::cookieHeader() const
{
  std::string h;
  for (const auto& [name, value] : cookies_)
    h += (h.empty() ? "" : "; ") + name + "=" + value;
  return h;
}

std::map<std::string, std::string> RwsClient::cookies() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return cookies_;
}

// One request: the session cookies sent and kept, the time taken, the answer's status checked.
RwsResult RwsClient::call(const std::string& method, const std::string& path, const std::string& form, std::string* body)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto start = std::chrono::steady_clock::now();
  RwsResult r;
  httplib::Headers headers;
  if (!cookies_.empty())
    headers.emplace("Cookie", cookieHeader());
  auto res = method == "POST" ? http_->Post(path, headers, form, "application/x-www-form-urlencoded") : http_->Get(path, headers);
  r.elapsed_ms = msSince(start);
  if (!res)
  {
    r.error = describe(res.error());
    return r;
  }
  r.status = res->status;
  keepCookies(setCookies(res->headers));
  const bool ok = method == "POST" ? (res->status == 204 || res->status == 200) : res->status == 200;
  if (!ok)
  {
    r.error = method + " " + path + ": HTTP " + std::to_string(res->status) +
              (res->status == 401 ? " (user or password refused)"
                                  : res->status == 403 ? " (refused: not in auto mode, or no access)" : "");
    return r;
  }
  if (body)
    *body = res->body;
  r.ok = true;
  return r;
}

RwsResult RwsClient::setSpeedRatio(int percent)
{
  if (percent < 0 || percent > 100)
  {
    RwsResult r;
    r.error = "speed ratio " + std::to_string(percent) + " outside 0..100: not sent";
    return r;
  }
  return call("POST", "/rw/panel/speedratio?action=setspeedratio", "speed-ratio=" + std::to_string(percent), nullptr);
}

RwsResult RwsClient::getSpeedRatio(int& percent)
{
  std::string body;
  RwsResult r = call("GET", "/rw/panel/speedratio", "", &body);
  if (!r.ok)
    return r;
  const std::string text = rwsSpan(body, "speedratio");
  try
  {
    std::size_t used = 0;
    const int v = std::stoi(text, &used);
    if (used != text.size() || v < 0 || v > 100)
      throw std::invalid_argument(text);
    percent = v;
  }
  catch (const std::exception&)
  {
    r.ok = false;
    r.error = "the controller's speed ratio answer has no readable value ('" + text + "')";
  }
  return r;
}

RwsResult RwsClient::getOperationMode(std::string& mode)
{
  std::string body;
  RwsResult r = call("GET", "/rw/panel/opmode", "", &body);
  if (!r.ok)
    return r;
  mode = rwsSpan(body, "opmode");
  if (mode.empty())
  {
    r.ok = false;
    r.error = "the controller's operating mode answer has no opmode";
  }
  return r;
}

}  // namespace robot_interface
