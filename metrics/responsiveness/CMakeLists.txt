# The built-in 'responsiveness' metric evaluator (class in metrics/common, shared with tests and authors).
evtol_add_plugin(responsiveness KIND metric SOURCES plugin.cpp LINK_LIBS evtol::metrics_common)
