// tether_link: the tether tests' link emulator as a tool, for trying a
// two-host set by hand or for longer runs than CI's (docs/tether.md).
//
//   ip netns add veh && ip netns add top
//   tether_link --a veh=10.77.0.2 --b top=10.77.0.1 --loss 20 --delay 200
//
// then, on its standard input: cut, restore, loss PCT, delay MS, rate BPS,
// queue BYTES, stats, quit. SIGUSR1 cuts, SIGUSR2 restores; `quit`, SIGINT or
// SIGTERM closes the link and prints its counters (the end of the input does
// not: started with </dev/null it runs until a signal).
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "afeis/common/flags.hpp"
#include "tether_link.hpp"

namespace {

using afeis::Result;
using afeis::tether::Impairment;
using afeis::tether::LinkEnd;

// "NS=10.77.0.2" → the namespace and the address; the error names the flag.
Result<LinkEnd> parse_end(const std::string& flag, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return afeis::Error{"--" + flag + ": '" + text + "' is not NAMESPACE=ADDRESS (like veh=10.77.0.2)"};
  }
  LinkEnd e;
  e.netns = text.substr(0, eq);
  e.address = text.substr(eq + 1);
  return e;
}

// Applies one command line of the input; returns what to print.
std::string command(afeis::tether::TetherLink& link, const std::string& line, bool* quit) {
  std::istringstream in(line);
  std::string word;
  double value = 0;
  in >> word;
  if (word.empty()) return "";
  if (word == "quit") {
    *quit = true;
    return "";
  }
  if (word == "stats") return describe(link.stats());
  if (word == "cut") {
    link.cut();
    return "cut";
  }
  if (word == "restore") {
    link.restore();
    return "restored";
  }
  Impairment i = link.impairment();
  if (!(in >> value)) return "error: '" + line + "': " + word + " needs a number";
  if (word == "loss") i.loss = value / 100.0;
  else if (word == "delay") i.delay = std::chrono::microseconds(static_cast<long long>(value * 1000.0));
  else if (word == "rate") i.rate_bps = static_cast<std::uint64_t>(value);
  else if (word == "queue") i.queue_bytes = static_cast<std::size_t>(value);
  else return "error: '" + line + "': unknown command (cut, restore, loss, delay, rate, queue, stats, quit)";
  const afeis::Status st = link.set(i);
  return st.ok() ? "ok" : "error: " + st.message();
}

}  // namespace

int main(int argc, char** argv) {
  afeis::Flags flags("tether_link", "--a NS=ADDR --b NS=ADDR [--loss PCT] [--delay MS] [--rate BPS] ...",
                     "Joins two network namespaces with TUN devices and carries IP packets between them with "
                     "loss, delay, a rate limit and cuts (docs/tether.md). Needs root.");
  flags.value("a", "NS=ADDR", "one end: a namespace of `ip netns` and its address on the link")
      .value("b", "NS=ADDR", "the other end")
      .value("device", "NAME", "the TUN device's name in both namespaces", "tether0")
      .value("loss", "PCT", "packets dropped in each direction [%]", "0")
      .value("delay", "MS", "one-way delay [ms]", "0")
      .value("rate", "BPS", "rate limit in each direction [bit/s]; 0: none", "0")
      .value("queue", "BYTES", "with a rate: bytes that may wait before a packet is dropped", "65536")
      .value("seed", "N", "seed of the loss", "1");
  switch (flags.parse(std::vector<std::string>(argv + 1, argv + argc))) {
    case afeis::Flags::Outcome::kHelp: return afeis::kExitOk;
    case afeis::Flags::Outcome::kError: return afeis::kExitUsage;
    case afeis::Flags::Outcome::kRun: break;
  }
  if (!flags.has("a") || !flags.has("b")) return flags.usage_error("--a and --b are required");
  auto a = parse_end("a", *flags.get("a"));
  auto b = parse_end("b", *flags.get("b"));
  if (!a.ok()) return flags.usage_error(a.error().message);
  if (!b.ok()) return flags.usage_error(b.error().message);
  a->peer = b->address;
  b->peer = a->address;
  a->device = b->device = *flags.get("device");
  auto loss = flags.get_double("loss", 0, 100);
  auto delay = flags.get_double("delay", 0, 60000);
  auto rate = flags.get_int("rate", 0, 100'000'000'000);
  auto queue = flags.get_int("queue", 1500, 1 << 30);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  for (const auto* r : {&loss, &delay}) {
    if (!r->ok()) return flags.usage_error(r->error().message);
  }
  for (const auto* r : {&rate, &queue, &seed}) {
    if (!r->ok()) return flags.usage_error(r->error().message);
  }
  Impairment im;
  im.loss = *loss / 100.0;
  im.delay = std::chrono::microseconds(static_cast<long long>(*delay * 1000.0));
  im.rate_bps = static_cast<std::uint64_t>(*rate);
  im.queue_bytes = static_cast<std::size_t>(*queue);

  // Signals are read from a signalfd; blocked before any thread exists.
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  const int sfd = signalfd(-1, &set, SFD_CLOEXEC);
  auto link = afeis::tether::TetherLink::open(*a, *b, im, static_cast<std::uint64_t>(*seed));
  if (!link.ok()) {
    std::cerr << "tether_link: " << link.error().message << "\n";
    return afeis::kExitFailed;
  }
  std::cerr << "tether_link: " << a->netns << " " << a->address << " <-> " << b->netns << " " << b->address
            << " up (loss " << *loss << " %, delay " << *delay << " ms, rate " << *rate << " bit/s)\n";
  bool quit = false;
  bool input_open = true;
  std::string pending;
  while (!quit) {
    pollfd fds[2] = {{sfd, POLLIN, 0}, {input_open ? STDIN_FILENO : -1, POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) continue;
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo si{};
      if (::read(sfd, &si, sizeof si) == sizeof si) {
        if (si.ssi_signo == SIGUSR1) (*link)->cut(), std::cout << "cut" << std::endl;
        else if (si.ssi_signo == SIGUSR2) (*link)->restore(), std::cout << "restored" << std::endl;
        else quit = true;
      }
    }
    if (fds[1].revents & (POLLIN | POLLHUP)) {
      char buf[512];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        input_open = false;  // the end of the input: it runs on, stopped by a signal
        continue;
      }
      pending.append(buf, static_cast<std::size_t>(n));
      for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
        const std::string out = command(**link, pending.substr(0, nl), &quit);
        pending.erase(0, nl + 1);
        if (!out.empty()) std::cout << out << std::endl;
      }
    }
  }
  std::cout << describe((*link)->stats()) << std::endl;
  return afeis::kExitOk;
}
