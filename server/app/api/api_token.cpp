#include "api/api_token.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hitch::app {

namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  throw std::runtime_error("API token file " + file.string() + ": " + what);
}

bool plausible(const std::string& token) {
  if (token.size() < 16 || token.size() > 256) return false;
  for (const char c : token) {
    if (c <= ' ' || c > '~') return false;
  }
  return true;
}

std::string random_hex_token(const std::filesystem::path& file) {
  std::array<unsigned char, 32> bytes{};
  const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(file, std::string("cannot open /dev/urandom: ") + std::strerror(errno));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n <= 0 && errno != EINTR) {
      ::close(fd);
      fail(file, "cannot read /dev/urandom");
    }
    if (n > 0) got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (const unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return token;
}

std::string read_token_file(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) fail(file, std::strerror(errno));
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    std::ostringstream mode;
    mode << std::oct << (st.st_mode & 0777);
    fail(file, "is accessible by group or others (mode 0" + mode.str() +
                   "); make it private with chmod 600");
  }
  std::ifstream in(file);
  if (!in) fail(file, "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string token = ss.str();
  const auto first = token.find_first_not_of(" \t\r\n");
  const auto last = token.find_last_not_of(" \t\r\n");
  token = first == std::string::npos ? std::string() : token.substr(first, last - first + 1);
  if (!plausible(token)) {
    fail(file, "must hold 16 to 256 printable characters without spaces (it has " +
                   std::to_string(token.size()) + ")");
  }
  return token;
}

}  // namespace

OperatorToken resolve_operator_token(const std::string& configured,
                                     const std::filesystem::path& file) {
  if (!configured.empty()) return {configured, "configuration", false};
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) return {read_token_file(file), file.string(), false};
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path(), ec);
  const std::string token = random_hex_token(file);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) return {read_token_file(file), file.string(), false};  // lost a race
    fail(file, std::string("cannot be created: ") + std::strerror(errno));
  }
  const std::string text = token + "\n";
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                       ::fsync(fd) == 0;
  ::close(fd);
  if (!written) {
    ::unlink(file.c_str());
    fail(file, "cannot be written (disk full?)");
  }
  return {token, file.string(), true};
}

}  // namespace hitch::app
