// hmi_user: the HMI's users in the cell's database, from the command line (the first supervisor,
// a forgotten password). The password is read from standard input (one line), never an argument.
//   hmi_user DATABASE_URL add NAME operator|supervisor
//   hmi_user DATABASE_URL password NAME
//   hmi_user DATABASE_URL remove NAME
//   hmi_user DATABASE_URL list
#include <chrono>
#include <iostream>

#include "cell_hmi/api.h"
#include "cell_process/database.h"

namespace
{

double wallS() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

std::string readPassword()
{
  std::string password;
  std::getline(std::cin, password);
  if (!password.empty() && password.back() == '\r')
    password.pop_back();
  return password;
}

int usage()
{
  std::cerr << "usage: hmi_user DATABASE_URL add NAME operator|supervisor   (the password on stdin)\n"
               "       hmi_user DATABASE_URL password NAME                   (the new password on stdin)\n"
               "       hmi_user DATABASE_URL remove NAME\n"
               "       hmi_user DATABASE_URL list\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv)
{
  if (argc < 3)
    return usage();
  const std::string url = argv[1], command = argv[2];
  try
  {
    auto db = cell_process::Database::open(url);
    if (command == "add" && argc == 5)
    {
      const auto role = cell_hmi::parseRole(argv[4]);
      if (!role)
        return usage();
      cell_hmi::Api::addUser(*db, argv[3], *role, readPassword(), wallS());
      std::cout << "added " << argv[3] << " (" << argv[4] << ")\n";
      return 0;
    }
    if (command == "password" && argc == 4)
    {
      auto user = db->user(argv[3]);
      if (!user)
        throw std::invalid_argument(std::string("no user '") + argv[3] + "'");
      const std::string password = readPassword();
      if (const std::string p = cell_hmi::passwordProblem(password); !p.empty())
        throw std::invalid_argument(p);
      user->password_hash = cell_hmi::hashPassword(password);
      user->updated_s = wallS();
      db->updateUser(*user);
      std::cout << "password of " << argv[3] << " changed\n";
      return 0;
    }
    if (command == "remove" && argc == 4)
    {
      if (!db->removeUser(argv[3]))
        throw std::invalid_argument(std::string("no user '") + argv[3] + "'");
      std::cout << "removed " << argv[3] << "\n";
      return 0;
    }
    if (command == "list" && argc == 3)
    {
      for (const auto& u : db->users())
        std::cout << u.name << " " << u.role << "\n";
      return 0;
    }
    return usage();
  }
  catch (const std::exception& e)
  {
    std::cerr << "hmi_user: " << e.what() << "\n";
    return 1;
  }
}
