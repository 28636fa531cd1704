#include "loosepack/sweep/machine.hpp"

#include <fstream>
#include <iterator>
#include <thread>

#include <fmt/format.h>

#include "loosepack/build_info.hpp"
#include "loosepack/io/shell_quote.hpp"

namespace loosepack::sweep {

std::string this_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line, word;
  const auto flush = [&] {
    const bool plain = !word.empty() && word.find_first_of(" '\"\\$`*?;&|<>()") == std::string::npos;
    if (!line.empty()) line += ' ';
    line += plain ? word : shell_quoted(word);
    word.clear();
  };
  for (char c : raw) {
    if (c == '\0') flush();
    else word += c;
  }
  if (!word.empty()) flush();
  return line;
}

std::string utc_time(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json machine_description() {
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  long mem_kb = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    if (key == "MemTotal:") {
      meminfo >> mem_kb;
      break;
    }
    meminfo.ignore(256, '\n');
  }
  return {{"cpu", cpu},
          {"cores", std::thread::hardware_concurrency()},
          {"memory_gb", fmt::format("{:.1f}", mem_kb / 1048576.0)},
          {"loosepack", LOOSEPACK_VERSION},
          {"commit", LOOSEPACK_COMMIT}};
}

}  // namespace loosepack::sweep
