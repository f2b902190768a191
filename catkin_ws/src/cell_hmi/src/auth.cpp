#include "cell_hmi/auth.h"

#include <sodium.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace cell_hmi
{
namespace
{

void startSodium()
{
  if (sodium_init() < 0)
    throw std::runtime_error("libsodium cannot start");
}

}  // namespace

const char* roleName(Role role) { return role == Role::Supervisor ? "supervisor" : "operator"; }

std::optional<Role> parseRole(const std::string& name)
{
  if (name == "operator")
    return Role::Operator;
  if (name == "supervisor")
    return Role::Supervisor;
  return std::nullopt;
}

std::string hashPassword(const std::string& password)
{
  startSodium();
  char out[crypto_pwhash_STRBYTES];
  if (crypto_pwhash_str_alg(out, password.data(), password.size(), crypto_pwhash_OPSLIMIT_INTERACTIVE,
                            crypto_pwhash_MEMLIMIT_INTERACTIVE, crypto_pwhash_ALG_ARGON2ID13) != 0)
    throw std::runtime_error("cannot hash the password (out of memory)");
  return out;
}

bool verifyPassword(const std::string& hash, const std::string& password)
{
  startSodium();
  if (hash.empty() || hash.size() >= crypto_pwhash_STRBYTES || hash.find('\0') != std::string::npos)
    return false;
  return crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

std::string passwordProblem(const std::string& password)
{
  if (password.size() < 10)
    return "a password has at least 10 characters";
  if (password.size() > 128)
    return "a password has at most 128 characters";
  return "";
}

std::string userNameProblem(const std::string& name)
{
  if (name.empty() || name.size() > 32)
    return "a user name has 1 to 32 characters";
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      return "a user name has only letters, digits, '_', '.' and '-'";
  return "";
}

LoginLimiter::LoginLimiter(int free_failures, double max_lock_s) : free_failures_(free_failures), max_lock_s_(max_lock_s) {}

double LoginLimiter::wait(const Count& c, double now_s) const
{
  if (c.failures < free_failures_)
    return 0.0;
  const double lock = std::min(max_lock_s_, std::pow(2.0, c.failures - free_failures_));
  return std::max(0.0, c.last_s + lock - now_s);
}

double LoginLimiter::waitS(const std::string& user, const std::string& client, double now_s) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  double w = 0.0;
  if (const auto u = users_.find(user); u != users_.end())
    w = std::max(w, wait(u->second, now_s));
  if (const auto c = clients_.find(client); c != clients_.end())
    w = std::max(w, wait(c->second, now_s));
  return w;
}

void LoginLimiter::failed(const std::string& user, const std::string& client, double now_s)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (Count* c : { &users_[user], &clients_[client] })
  {
    ++c->failures;
    c->last_s = now_s;
  }
  // Bounded memory: a flood of made-up names keeps only the newest entries.
  for (auto* m : { &users_, &clients_ })
    if (m->size() > 10000)
    {
      auto oldest = std::min_element(m->begin(), m->end(), [](const auto& a, const auto& b) { return a.second.last_s < b.second.last_s; });
      m->erase(oldest);
    }
}

void LoginLimiter::succeeded(const std::string& user, const std::string& client)
{
  std::lock_guard<std::mutex> lock(mutex_);
  users_.erase(user);
  clients_.erase(client);
}

LoginSessions::LoginSessions(double idle_s, double max_s) : idle_s_(idle_s), max_s_(max_s) {}

std::string LoginSessions::open(const std::string& user, Role role, double now_s)
{
  Entry e;
  e.login = { user, role, randomToken() };
  e.opened_s = e.seen_s = now_s;
  const std::string token = randomToken();
  std::lock_guard<std::mutex> lock(mutex_);
  sessions_[token] = e;
  return token;
}

std::optional<Login> LoginSessions::find(const std::string& token, double now_s)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = sessions_.find(token);
  if (it == sessions_.end())
    return std::nullopt;
  if (now_s - it->second.seen_s > idle_s_ || now_s - it->second.opened_s > max_s_)
  {
    sessions_.erase(it);
    return std::nullopt;
  }
  it->second.seen_s = now_s;
  return it->second.login;
}

void LoginSessions::close(const std::string& token)
{
  std::lock_guard<std::mutex> lock(mutex_);
  sessions_.erase(token);
}

void LoginSessions::closeUser(const std::string& user)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = sessions_.begin(); it != sessions_.end();)
    it = it->second.login.user == user ? sessions_.erase(it) : std::next(it);
}

std::size_t LoginSessions::size() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return sessions_.size();
}

std::string randomToken(std::size_t bytes)
{
  startSodium();
  std::string raw(bytes, '\0');
  randombytes_buf(raw.data(), raw.size());
  std::string hex(2 * bytes + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), reinterpret_cast<const unsigned char*>(raw.data()), raw.size());
  hex.pop_back();
  return hex;
}

bool sameSecret(const std::string& a, const std::string& b)
{
  return a.size() == b.size() && sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace cell_hmi
