// Broken on purpose: the descriptor claims a struct_size smaller than ABI 1.0's descriptor.
#include <evtol/plugin/abi.h>

namespace {
const evtol_plugin_descriptor kDescriptor{16u,
                                          EVTOL_ABI_MAJOR,
                                          EVTOL_ABI_MINOR,
                                          EVTOL_KIND_CONTROLLER,
                                          "small_struct",
                                          "1.0.0",
                                          "",
                                          0,
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr};
const evtol_plugin_descriptor* const kList[] = {&kDescriptor};
const evtol_plugin_list kPlugins{sizeof(evtol_plugin_list), EVTOL_ABI_MAJOR, EVTOL_ABI_MINOR, 1,
                                 kList};
}  // namespace

extern "C" EVTOL_PLUGIN_EXPORT const evtol_plugin_list* evtol_plugin_entry(uint32_t, uint32_t) {
  return &kPlugins;
}
