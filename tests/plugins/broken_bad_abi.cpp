// Broken on purpose: claims plugin ABI major 2 (the engine speaks 1). Written against the raw C
// ABI.
#include <evtol/plugin/abi.h>

namespace {
void* create(const evtol_host*, const evtol_vehicle_info*, const evtol_params*, char*, size_t) {
  return nullptr;
}
void destroy(void*) {}
evtol_status reset(void*, const evtol_state*, const evtol_route_view*, char*, size_t) {
  return EVTOL_OK;
}
evtol_status update(void*, const evtol_state*, const evtol_route_view*, double, evtol_command*,
                    char*, size_t) {
  return EVTOL_OK;
}
const evtol_controller_vtable kVtable{sizeof(evtol_controller_vtable), reset, update, nullptr,
                                      nullptr};
const evtol_plugin_descriptor kDescriptor{sizeof(evtol_plugin_descriptor),
                                          2u,
                                          0u,
                                          EVTOL_KIND_CONTROLLER,
                                          "bad_abi",
                                          "9.0.0",
                                          "built for a future ABI",
                                          0,
                                          nullptr,
                                          create,
                                          destroy,
                                          &kVtable};
const evtol_plugin_descriptor* const kList[] = {&kDescriptor};
const evtol_plugin_list kPlugins{sizeof(evtol_plugin_list), 2u, 0u, 1, kList};
}  // namespace

extern "C" EVTOL_PLUGIN_EXPORT const evtol_plugin_list* evtol_plugin_entry(uint32_t, uint32_t) {
  return &kPlugins;  // ignores the host's major on purpose
}
