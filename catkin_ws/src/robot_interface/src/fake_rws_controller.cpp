#include "robot_interface/fake_rws_controller.h"

#include <httplib.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <chrono>
#include <cstdio>

namespace robot_interface
{
namespace
{

std::string hex(const unsigned char* data, std::size_t n)
{
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i)
  {
    s += digits[data[i] >> 4];
    s += digits[data[i] & 0xF];
  }
  return s;
}

std::string randomHex(std::size_t bytes)
{
  std::vector<unsigned char> b(bytes);
  if (RAND_bytes(b.data(), static_cast<int>(b.size())) != 1)
    throw std::runtime_error("RAND_bytes failed");
  return hex(b.data(), b.size());
}

// key="value" or key=value pairs of a Digest Authorization header.
std::map<std::string, std::string> digestFields(const std::string& header)
{
  std::map<std::string, std::string> f;
  std::size_t i = header.find(' ');
  if (i == std::string::npos || header.compare(0, i, "Digest") != 0)
    return f;
  while (i < header.size())
  {
    while (i < header.size() && (header[i] == ' ' || header[i] == ','))
      ++i;
    const auto eq = header.find('=', i);
    if (eq == std::string::npos)
      break;
    const std::string key = header.substr(i, eq - i);
    std::string value;
    i = eq + 1;
    if (i < header.size() && header[i] == '"')
    {
      const auto close = header.find('"', i + 1);
      if (close == std::string::npos)
        break;
      value = header.substr(i + 1, close - i - 1);
      i = close + 1;
    }
    else
    {
      const auto comma = header.find(',', i);
      value = header.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
      i = comma == std::string::npos ? header.size() : comma;
    }
    f[key] = value;
  }
  return f;
}

std::string page(const std::string& title, const std::string& li_class, const std::string& span_class, const std::string& value)
{
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<html xmlns=\"http://www.w3.org/1999/xhtml\">\n<head>\n<title>" + title +
         "</title>\n<base href=\"http://localhost/\"/>\n</head>\n<body>\n<div class=\"state\">\n<a href=\"rw/panel/" + title +
         "\" rel=\"self\"></a>\n<ul>\n<li class=\"" + li_class + "\" title=\"" + title + "\">\n<span class=\"" + span_class +
         "\">" + value + "</span>\n</li>\n</ul>\n</div>\n</body>\n</html>\n";
}

std::string cookieValue(const httplib::Request& req, const std::string& name)
{
  const std::string cookies = req.get_header_value("Cookie");
  const std::string key = name + "=";
  std::size_t i = 0;
  while ((i = cookies.find(key, i)) != std::string::npos)
  {
    if (i == 0 || cookies[i - 1] == ' ' || cookies[i - 1] == ';')
    {
      const auto end = cookies.find(';', i);
      return cookies.substr(i + key.size(), end == std::string::npos ? std::string::npos : end - i - key.size());
    }
    i += key.size();
  }
  return "";
}

}  // namespace

std::string md5Hex(const std::string& s)
{
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(s.data(), s.size(), md, &n, EVP_md5(), nullptr) != 1)
    throw std::runtime_error("EVP_Digest(MD5) failed");
  return hex(md, n);
}

FakeRwsController::FakeRwsController(std::map<std::string, std::string> users) : users_(std::move(users)) {}

FakeRwsController::~FakeRwsController() { stop(); }

std::string FakeRwsController::challenge()
{
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string nonce = randomHex(16);
  nonces_.insert(nonce);
  ++challenges_;
  return std::string("Digest realm=\"") + kRealm + "\", qop=\"auth\", nonce=\"" + nonce + "\", algorithm=MD5";
}

bool FakeRwsController::authorised(const httplib::Request& req, const std::string& method, std::string& new_session)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string session = cookieValue(req, "-http-session-");
    if (!session.empty() && sessions_open_.count(session))
      return true;
  }
  auto f = digestFields(req.get_header_value("Authorization"));
  if (f.empty() || f["realm"] != kRealm || f["qop"] != "auth")
    return false;
  std::string password;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto user = users_.find(f["username"]);
    if (user == users_.end() || !nonces_.count(f["nonce"]))
      return false;
    password = user->second;
  }
  // The uri is the request's own (path and query).
  if (f["uri"].compare(0, req.path.size(), req.path) != 0)
    return false;
  const std::string ha1 = md5Hex(f["username"] + ":" + kRealm + ":" + password);
  const std::string ha2 = md5Hex(method + ":" + f["uri"]);
  const std::string expected = md5Hex(ha1 + ":" + f["nonce"] + ":" + f["nc"] + ":" + f["cnonce"] + ":auth:" + ha2);
  if (expected != f["response"])
    return false;
  std::lock_guard<std::mutex> lock(mutex_);
  new_session = randomHex(12);
  sessions_open_.insert(new_session);
  ++sessions_;
  return true;
}

int FakeRwsController::start(const std::string& host, int port)
{
  stop();
  server_ = std::make_unique<httplib::Server>();
  auto guard = [this](const std::string& method, auto&& handler) {
    return [this, method, handler](const httplib::Request& req, httplib::Response& res) {
      ++requests_;
      if (delay_ms_ > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_.load()));
      std::string session;
      if (!authorised(req, method, session))
      {
        res.status = 401;
        res.set_header("WWW-Authenticate", challenge());
        return;
      }
      if (!session.empty())
      {
        res.set_header("Set-Cookie", "-http-session-=" + session + "; Path=/; httponly");
        std::lock_guard<std::mutex> lock(mutex_);
        res.headers.emplace("Set-Cookie", "ABBCX=" + std::to_string(++counter_) + "; Path=/; httponly");
      }
      handler(req, res);
    };
  };
  server_->Get("/rw/panel/speedratio", guard("GET", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    res.set_content(page("speedratio", "pnl-speedratio", "speedratio", std::to_string(speed_ratio_)), "application/xhtml+xml");
  }));
  server_->Get("/rw/panel/opmode", guard("GET", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    res.set_content(page("opmode", "pnl-opmode", "opmode", opmode_), "application/xhtml+xml");
  }));
  server_->Post("/rw/panel/speedratio", guard("POST", [this](const httplib::Request& req, httplib::Response& res) {
    if (req.get_param_value("action") != "setspeedratio")
    {
      res.status = 400;
      return;
    }
    httplib::Params form;  // the body, application/x-www-form-urlencoded
    httplib::detail::parse_query_text(req.body, form);
    const auto field = form.find("speed-ratio");
    const std::string text = field == form.end() ? "" : field->second;
    int value = -1;
    try
    {
      std::size_t used = 0;
      value = std::stoi(text, &used);
      if (used != text.size())
        value = -1;
    }
    catch (const std::exception&)
    {
      value = -1;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (value < 0 || value > 100)
      res.status = 400;
    else if (opmode_ != "AUTO")
      res.status = 403;
    else
    {
      speed_ratio_ = value;
      history_.push_back(value);
      res.status = 204;
    }
  }));
  const int bound = port == 0 ? server_->bind_to_any_port(host.c_str()) : (server_->bind_to_port(host.c_str(), port) ? port : -1);
  if (bound < 0)
  {
    server_.reset();
    return -1;
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  for (int i = 0; i < 2000 && !server_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return bound;
}

void FakeRwsController::stop()
{
  if (server_)
    server_->stop();
  if (thread_.joinable())
    thread_.join();
  server_.reset();
}

int FakeRwsController::speedRatio() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return speed_ratio_;
}

void FakeRwsController::setOperationMode(const std::string& mode)
{
  std::lock_guard<std::mutex> lock(mutex_);
  opmode_ = mode;
}

std::vector<int> FakeRwsController::history() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return history_;
}

}  // namespace robot_interface
