// Broken on purpose: the entry symbol exists but returns NULL (as for a host ABI it cannot serve).
#include <evtol/plugin/abi.h>

extern "C" EVTOL_PLUGIN_EXPORT const evtol_plugin_list* evtol_plugin_entry(uint32_t, uint32_t) {
  return nullptr;
}
