// The 'responsiveness' evaluator as a dlopen'able plugin; the evaluator itself is header-only in
// metrics/common so that tests and plugin authors can use it without loading a library.
#include <evtol/metrics_common/responsiveness.hpp>

EVTOL_PLUGIN_LIBRARY(evtol::metrics::Responsiveness)
