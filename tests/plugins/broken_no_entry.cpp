// Broken on purpose: a shared object that exports something, but not evtol_plugin_entry.
#include <evtol/plugin/abi.h>

extern "C" EVTOL_PLUGIN_EXPORT int evtol_plugin_entry_misspelt(void) { return 1; }
