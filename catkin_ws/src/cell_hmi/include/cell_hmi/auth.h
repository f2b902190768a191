// The HMI's door: password hashes, failed-login limits and login sessions with their CSRF tokens.
// ROS-free; times are steady seconds given by the caller (tests pass their own clock).
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace cell_hmi
{

/// The two roles (issue 21): an operator runs sessions and intervenes; a supervisor may also
/// change parameters outside the strategy's defaults (within the catalogue's limits) and manage
/// users.
enum class Role
{
  Operator,
  Supervisor
};
const char* roleName(Role role);
/// "operator" / "supervisor"; nothing for any other text.
std::optional<Role> parseRole(const std::string& name);

/// argon2id (libsodium's crypto_pwhash_str: a random salt, the parameters inside the string).
/// Throws std::runtime_error when libsodium cannot start or runs out of memory.
std::string hashPassword(const std::string& password);
/// True when `password` matches `hash` (a string of hashPassword); false for any malformed hash.
bool verifyPassword(const std::string& hash, const std::string& password);
/// Why a new password is refused ("" when it is not): 10 to 128 bytes.
std::string passwordProblem(const std::string& password);
/// Why a user name is refused ("" when it is not): 1 to 32 of [A-Za-z0-9_.-].
std::string userNameProblem(const std::string& name);

/// Failed logins, per user name and per client address: after `free_failures` failures in a row
/// each further attempt waits 2^(n - free_failures) s after the last failure (at most
/// `max_lock_s`), whatever password it brings. A success clears the name's and the client's count.
class LoginLimiter
{
public:
  explicit LoginLimiter(int free_failures = 5, double max_lock_s = 300.0);
  /// Seconds to wait before an attempt for `user` from `client` is looked at (0: now).
  double waitS(const std::string& user, const std::string& client, double now_s) const;
  void failed(const std::string& user, const std::string& client, double now_s);
  void succeeded(const std::string& user, const std::string& client);

private:
  struct Count
  {
    int failures = 0;
    double last_s = 0.0;
  };
  double wait(const Count& c, double now_s) const;
  int free_failures_;
  double max_lock_s_;
  mutable std::mutex mutex_;
  std::map<std::string, Count> users_, clients_;
};

struct Login
{
  std::string user;
  Role role = Role::Operator;
  std::string csrf;  ///< the token every state-changing request must carry (X-CSRF-Token)
};

/// Login sessions: a random token (the cookie) per login, with its own random CSRF token; expires
/// after `idle_s` without a request or `max_s` after the login. Thread-safe.
class LoginSessions
{
public:
  explicit LoginSessions(double idle_s = 1800.0, double max_s = 12 * 3600.0);
  /// A new session; returns its token (64 hex digits).
  std::string open(const std::string& user, Role role, double now_s);
  /// The login of `token`, refreshed, or nothing when unknown or expired (then dropped).
  std::optional<Login> find(const std::string& token, double now_s);
  void close(const std::string& token);
  /// Ends every session of `user` (removed, or the role changed).
  void closeUser(const std::string& user);
  std::size_t size() const;

private:
  struct Entry
  {
    Login login;
    double opened_s = 0.0, seen_s = 0.0;
  };
  double idle_s_, max_s_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> sessions_;
};

/// 2 * bytes random hex digits (libsodium's randombytes).
std::string randomToken(std::size_t bytes = 32);
/// Compares in time independent of where they differ (sodium_memcmp).
bool sameSecret(const std::string& a, const std::string& b);

}  // namespace cell_hmi
