#include "service.hpp"

namespace afeis::services {

int run_started(const CommonOptions& common, const std::string& name,
                const std::function<Result<std::unique_ptr<Service>>()>& make) {
  install_stop_handlers();
  auto service = make();
  if (!service.ok()) {
    log_error(service.error().message);
    return kExitFailed;
  }
  auto node = Node::create(common, "afeis " + name);
  if (!node.ok()) {
    log_error(node.error().message);
    return kExitFailed;
  }
  Service& s = **service;
  if (auto st = s.open(**node); !st.ok()) {
    log_error(st.message());
    return kExitFailed;
  }
  if (common.security) log_info("security: identity " + common.security->certificate);
  log_info("ready on domain " + std::to_string(common.domain) + (common.security ? " (secure)" : ""));
  int exit = kExitOk;
  while (!stop_requested()) {
    if (s.period().count() > 0) (*node)->wait(s.period());
    auto more = s.turn();
    if (!more.ok()) {
      log_error(more.error().message);
      exit = kExitFailed;
      break;
    }
    if (!*more) break;
  }
  s.close();
  log_info("stopped");
  // The service's readers and writers belong to the node: the service goes first.
  service->reset();
  return exit;
}

}  // namespace afeis::services
