// The skeleton every service runs (docs/services.md): a service is its
// settings, a core without DDS, and a thin DDS shell, the `Service` below.
// run_service runs the common steps in one order, so a new service is its
// three parts and nothing else:
//   flags → settings → log → stop handlers → make (journals) → node → open → loop → close.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "log.hpp"
#include "node.hpp"
#include "options.hpp"

namespace afeis::services {

// A service's DDS shell: translates samples into its core's inputs and its
// core's outputs into samples. Called from the service's one thread.
class Service {
 public:
  virtual ~Service() = default;
  // Opens the readers and writers on `node` (which outlives the service) and
  // publishes what the service announces once (capabilities, vocabulary).
  // An error ends the process (exit 1).
  virtual Status open(Node& node) = 0;
  // One pass of the loop: take what arrived, feed the core, write what it
  // produced. Returns false when the service is done by itself (a camera that
  // ended with exit_at_end, a console's --duration). An error ends the
  // process (exit 1), after close().
  virtual Result<bool> turn() = 0;
  // After the loop, whether it stopped or failed: last words (a final
  // status, a summary). Never fails.
  virtual void close() {}
  // The longest the loop sleeps waiting for reader news before the next
  // turn; zero: no wait (turn() blocks by itself, e.g. on a camera).
  virtual std::chrono::milliseconds period() const = 0;
};

// What run_service needs to know of one service.
template <typename Settings>
struct ServiceDef {
  // The command, its usage and about text, and the service's own flags;
  // run_service adds the common ones.
  Flags flags;
  // The settings from the flags and the YAML file they name, with every
  // input file the user named loaded. An error is a usage error (exit 2):
  // nothing has started yet.
  std::function<Result<Settings>(const Flags&)> settings;
  // "interpreter interp-1": the log's prefix; the participant is "afeis " + it.
  std::function<std::string(const Settings&)> name;
  // Builds the service (its journal, its adapter, its core). An error is a
  // failure at run time (exit 1).
  std::function<Result<std::unique_ptr<Service>>(Settings&&, const CommonOptions&)> make;
  // The service's instance id ("sim-1"): its identity's name in --security DIR.
  std::function<std::string(const Settings&)> id;
};

// The steps after the settings; see run_service.
int run_started(const CommonOptions& common, const std::string& name,
                const std::function<Result<std::unique_ptr<Service>>()>& make);

// Runs the service `def` with the command line `args` until SIGINT/SIGTERM
// or until it is done. Exit codes: 0 for --help or a clean stop, 2 for a bad
// flag, setting or input file, 1 for a failure at run time (logged).
template <typename Settings>
int run_service(ServiceDef<Settings> def, const std::vector<std::string>& args) {
  CommonOptions common;
  if (auto exit = parse_service_flags(def.flags, args, &common)) return *exit;
  auto settings = def.settings(def.flags);
  if (!settings.ok()) return def.flags.usage_error(settings.error().message);
  if (auto st = use_identity(&common, def.id(*settings)); !st.ok()) return def.flags.usage_error(st.message());
  const std::string name = def.name(*settings);
  set_log(name, common.log_level);
  return run_started(common, name, [&]() { return def.make(std::move(*settings), common); });
}

}  // namespace afeis::services
