// afeis: one program, one subcommand per job.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "afeis/common/flags.hpp"
#include "launch.hpp"
#include "services.hpp"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

const Subcommand kSubcommands[] = {
    {"dryrun", "rehearse a program: gesture names or a frame stream in, statements out",
     afeis::app::run_dryrun},
    {"keymap", "keymap tools: 'afeis keymap check DIR' validates a keymap set",
     afeis::app::run_keymap},
    {"synth", "the synthetic diver: 'afeis synth dataset|video|sheet'", afeis::app::run_synth},
    {"calibrate", "the glove's colour range from a sample image", afeis::app::run_calibrate},
    {"collect", "a guided capture of your own glove data for train and eval", afeis::app::run_collect},
    {"train", "train the gesture CNN on synthetic frames or an image folder", afeis::app::run_train},
    {"eval", "accuracy of a model on synthetic frames or an image folder", afeis::app::run_eval},
    {"trials", "the paper's field trials on the synthetic diver: the table of successes per task and keymap",
     afeis::app::run_trials},
    {"demo", "the main job: a simulated diver programs a simulated vehicle over DDS", afeis::services::run_demo},
    {"recognizer", "service: camera -> gestures on gesture/frames", afeis::services::run_recognizer},
    {"interpreter", "service: gestures -> AFEIS programs on vehicle/programs", afeis::services::run_interpreter},
    {"vehicle", "service: hosts a robot adapter, runs programs, acknowledges them", afeis::services::run_vehicle},
    {"console", "the topside view in text: gestures, state, vehicles, programs, acks", afeis::services::run_console},
    {"record", "every topic to an MCAP file; 'afeis record info FILE' tells what one holds",
     afeis::services::run_record},
    {"replay", "publish a recorded MCAP file's samples again (--from gesture/frames: the recognizer's only)",
     afeis::services::run_replay},
    {"launch", "start a set of services from deploy/FILE.yaml; Ctrl-C stops them all", afeis::services::run_launch},
    {"security", "DDS Security: 'afeis security init DIR' and 'issue DIR --role R --name N'",
     afeis::app::run_security},
};

void print_help() {
  std::cout << "usage: afeis SUBCOMMAND [FLAGS]\n\n"
               "AFEIS: program an underwater robot with hand gestures.\n\nsubcommands:\n";
  for (const Subcommand& s : kSubcommands) {
    std::string name = s.name;
    name.resize(12, ' ');
    std::cout << "  " << name << s.summary << "\n";
  }
  std::cout << "\n'afeis SUBCOMMAND --help' tells more.\n";
}

// SIGPIPE's handler: none is needed, the write that met the closed pipe
// fails with EPIPE and that is reported (finish_output). A handler and not
// SIG_IGN, because an ignored signal stays ignored in the programs `afeis
// launch` starts, and a handled one is reset to the default by exec.
extern "C" void on_sigpipe(int) {}

void handle_sigpipe() {
  struct sigaction sa {};
  sa.sa_handler = on_sigpipe;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGPIPE, &sa, nullptr);
}

// The one check of the standard output, for every subcommand: what is still
// buffered is written, and a write that failed (a full disk, a closed pipe)
// turns a success into a failure (1), with the reason on stderr.
int finish_output(const std::string& command, int code) {
  // cout writes through stdout's buffer (synced with stdio): its flush is
  // stdout's, and the errno of the first failing one is the reason.
  errno = 0;
  std::cout.flush();
  int error = errno;
  const bool stream_failed = !std::cout.good();
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0;
  if (error == 0) error = errno;
  if (!flush_failed && !stream_failed && !std::ferror(stdout)) return code;
  // The write that failed was earlier (an output longer than stdout's
  // buffer): its errno is gone. The output is lost already; one more byte
  // written straight to it gives the reason again.
  if (error == 0 && ::write(STDOUT_FILENO, "\n", 1) < 0) error = errno;
  const std::string why = error != 0 ? std::strerror(error) : "a write failed earlier";
  std::cerr << command << ": cannot write the standard output: " << why << "\n";
  return code == afeis::kExitOk ? afeis::kExitFailed : code;
}

int run(const Subcommand& s, const std::vector<std::string>& args) {
  const std::string command = std::string("afeis ") + s.name;
  int code = afeis::kExitFailed;
  // The last resort: every known failure is a value by now; what still
  // throws is a bug, reported as one instead of an abort (exit 134).
  try {
    code = s.run(args);
  } catch (const std::exception& e) {
    std::cerr << command << ": internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << command << ": internal error: an unknown exception\n";
  }
  return finish_output(command, code);
}

}  // namespace

int main(int argc, char** argv) {
  handle_sigpipe();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_help();
    return finish_output("afeis", afeis::kExitUsage);
  }
  const std::string& name = args[0];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help();
    return finish_output("afeis", afeis::kExitOk);
  }
  if (name == "--version") {
    std::cout << "afeis 0.1.0\n";
    return finish_output("afeis", afeis::kExitOk);
  }
  for (const Subcommand& s : kSubcommands) {
    if (name == s.name) return run(s, {args.begin() + 1, args.end()});
  }
  std::cerr << "afeis: unknown subcommand '" << name << "'\nsee 'afeis --help'\n";
  return afeis::kExitUsage;
}
