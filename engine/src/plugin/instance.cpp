// Plugin instances: RAII over descriptor->create/destroy, and the status -> exception rule of the
// C seam (EVTOL_ERR_CONFIG -> ConfigError at the scenario's `type:`, else RuntimeError).
#include <algorithm>
#include <cstring>

#include "evtol/core/log.hpp"
#include "internal.hpp"

namespace evtol::plugin {

// ------------------------------------------------------------------ host services
namespace {
void host_log(void* ctx, evtol_log_level level, const char* plugin_name, const char* message) {
  // Called from plugin code: must never throw across the seam.
  try {
    auto* self = static_cast<HostBridge*>(ctx);
    spdlog::level::level_enum lvl = spdlog::level::info;
    switch (level) {
      case EVTOL_LOG_DEBUG:
        lvl = spdlog::level::debug;
        break;
      case EVTOL_LOG_INFO:
        lvl = spdlog::level::info;
        break;
      case EVTOL_LOG_WARN:
        lvl = spdlog::level::warn;
        break;
      case EVTOL_LOG_ERROR:
        lvl = spdlog::level::err;
        break;
    }
    const char* who = plugin_name ? plugin_name : self->name.c_str();
    if (who == self->name)
      self->logger->log(lvl, "{}", message ? message : "");
    else
      self->logger->log(lvl, "[{}] {}", who, message ? message : "");
  } catch (...) {
  }
}
}  // namespace

HostBridge::HostBridge(const std::string& plugin_name)
    : name(plugin_name), logger(log::get("plugin." + plugin_name)) {
  host.struct_size = sizeof(evtol_host);
  host.abi_major = EVTOL_ABI_MAJOR;
  host.abi_minor = EVTOL_ABI_MINOR;
  host.ctx = this;
  host.log = &host_log;
}

// ------------------------------------------------------------------ common part
InstanceCommon::~InstanceCommon() {
  if (self && info.descriptor) info.descriptor->destroy(self);
  self = nullptr;
  // `info.library` is released after this body: the code of destroy() stays mapped until then.
}

std::string InstanceCommon::label() const {
  return kind_name(info.kind) + " '" + info.name + "' (" + info.origin + ")";
}

namespace {
std::string message_of(const std::array<char, 4096>& err) {
  const auto* end = std::find(err.begin(), err.end(), '\0');
  std::string s(err.begin(), end);
  return s.empty() ? std::string("(the plugin gave no message)") : s;
}
}  // namespace

void InstanceCommon::fail(evtol_status status, const std::string& operation) const {
  const std::string msg = label() + ": " + operation + " failed: " + message_of(err);
  if (status == EVTOL_ERR_CONFIG) {
    const std::string key = request.key_path.empty() ? "type" : request.key_path + ".type";
    throw ConfigError(request.where, key, msg);
  }
  throw RuntimeError(msg);
}

void InstanceCommon::create(const evtol_vehicle_info* vehicle) {
  host = std::make_unique<HostBridge>(info.name);
  err.fill('\0');
  self = info.descriptor->create(&host->host, vehicle, params->c_params(), err.data(), err.size());
  if (!self) {
    const std::string key = request.key_path.empty() ? "type" : request.key_path + ".type";
    throw ConfigError(request.where, key, label() + ": create() refused: " + message_of(err));
  }
}

// ------------------------------------------------------------------ controller
ControllerInstance::ControllerInstance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ControllerInstance::ControllerInstance(ControllerInstance&&) noexcept = default;
ControllerInstance& ControllerInstance::operator=(ControllerInstance&&) noexcept = default;
ControllerInstance::~ControllerInstance() = default;

const PluginInfo& ControllerInstance::info() const { return impl_->info; }
const ResolvedParams& ControllerInstance::params() const { return *impl_->params; }

void ControllerInstance::reset(const evtol_state& initial, const evtol_route_view& route) {
  impl_->err.fill('\0');
  const evtol_status st =
      impl_->vt->reset(impl_->self, &initial, &route, impl_->err.data(), impl_->err.size());
  if (st != EVTOL_OK) impl_->fail(st, "reset()");
}

void ControllerInstance::update(const evtol_state& state, const evtol_route_view& route,
                                double dt_s, evtol_command& out) {
  impl_->err[0] = '\0';
  const evtol_status st = impl_->vt->update(impl_->self, &state, &route, dt_s, &out,
                                            impl_->err.data(), impl_->err.size());
  if (st != EVTOL_OK) impl_->fail(st, "update() at t = " + std::to_string(state.time_s) + " s");
}

std::vector<std::uint8_t> ControllerInstance::save_state() {
  if (!impl_->vt->save_state) return {};  // stateless plugin
  // First ask for the size (capacity 0), then fill a buffer of that size.
  std::size_t needed = 0;
  impl_->err.fill('\0');
  evtol_status st =
      impl_->vt->save_state(impl_->self, nullptr, 0, &needed, impl_->err.data(), impl_->err.size());
  if (st == EVTOL_OK && needed == 0) return {};
  if (st != EVTOL_OK && needed == 0) impl_->fail(st, "save_state()");
  std::vector<std::uint8_t> buf(needed);
  std::size_t written = 0;
  impl_->err.fill('\0');
  st = impl_->vt->save_state(impl_->self, buf.data(), buf.size(), &written, impl_->err.data(),
                             impl_->err.size());
  if (st != EVTOL_OK) impl_->fail(st, "save_state()");
  buf.resize(std::min(written, buf.size()));
  return buf;
}

void ControllerInstance::restore_state(std::span<const std::uint8_t> state) {
  if (!impl_->vt->restore_state) {
    if (state.empty()) return;
    throw RuntimeError(impl_->label() + ": cannot restore a checkpoint: the plugin is stateless");
  }
  impl_->err.fill('\0');
  const evtol_status st = impl_->vt->restore_state(impl_->self, state.data(), state.size(),
                                                   impl_->err.data(), impl_->err.size());
  if (st != EVTOL_OK) impl_->fail(st, "restore_state()");
}

// ------------------------------------------------------------------ metric
MetricInstance::MetricInstance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MetricInstance::MetricInstance(MetricInstance&&) noexcept = default;
MetricInstance& MetricInstance::operator=(MetricInstance&&) noexcept = default;
MetricInstance::~MetricInstance() = default;

const PluginInfo& MetricInstance::info() const { return impl_->info; }
const ResolvedParams& MetricInstance::params() const { return *impl_->params; }

std::vector<std::string> MetricInstance::required_columns() const {
  std::vector<std::string> out;
  for (const char* const* c = impl_->vt->required_columns; c && *c; ++c) out.emplace_back(*c);
  return out;
}

void MetricInstance::evaluate(const evtol_series_view& series, const evtol_vehicle_info* vehicle,
                              const evtol_result_sink& sink) {
  std::vector<std::string> missing;
  for (const auto& c : required_columns()) {
    bool found = false;
    for (std::size_t i = 0; i < series.column_count && !found; ++i)
      found = series.column_names[i] && c == series.column_names[i];
    if (!found) missing.push_back(c);
  }
  if (!missing.empty()) {
    std::string m, have;
    for (const auto& c : missing) m += (m.empty() ? "" : ", ") + c;
    for (std::size_t i = 0; i < series.column_count; ++i)
      have += std::string(have.empty() ? "" : ", ") +
              (series.column_names[i] ? series.column_names[i] : "?");
    const std::string key =
        impl_->request.key_path.empty() ? "type" : impl_->request.key_path + ".type";
    throw ConfigError(impl_->request.where, key,
                      impl_->label() + " needs the time-series column(s) " + m +
                          ", which this run did not record (recorded: " + have + ")");
  }
  impl_->err.fill('\0');
  const evtol_status st = impl_->vt->evaluate(impl_->self, &series, vehicle, &sink,
                                              impl_->err.data(), impl_->err.size());
  if (st != EVTOL_OK) impl_->fail(st, "evaluate()");
}

}  // namespace evtol::plugin
