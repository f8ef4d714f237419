// afeis: one program, one subcommand per job.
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
    {"train", "train the gesture CNN on synthetic frames or an image folder", afeis::app::run_train},
    {"eval", "accuracy of a model on synthetic frames or an image folder", afeis::app::run_eval},
    {"demo", "the main job: a simulated diver programs a simulated vehicle over DDS", afeis::services::run_demo},
    {"recognizer", "service: camera -> gestures on gesture/frames", afeis::services::run_recognizer},
    {"interpreter", "service: gestures -> AFEIS programs on vehicle/programs", afeis::services::run_interpreter},
    {"vehicle", "service: hosts a robot adapter, runs programs, acknowledges them", afeis::services::run_vehicle},
    {"console", "the topside view in text: gestures, state, vehicles, programs, acks", afeis::services::run_console},
    {"launch", "start a set of services from deploy/FILE.yaml; Ctrl-C stops them all", afeis::services::run_launch},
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_help();
    return afeis::kExitUsage;
  }
  const std::string& name = args[0];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help();
    return afeis::kExitOk;
  }
  if (name == "--version") {
    std::cout << "afeis 0.1.0\n";
    return afeis::kExitOk;
  }
  for (const Subcommand& s : kSubcommands) {
    if (name == s.name) return s.run({args.begin() + 1, args.end()});
  }
  std::cerr << "afeis: unknown subcommand '" << name << "'\nsee 'afeis --help'\n";
  return afeis::kExitUsage;
}
