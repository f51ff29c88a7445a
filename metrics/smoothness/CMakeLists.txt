# The built-in 'smoothness' metric evaluator (class in metrics/common, shared with tests and authors).
evtol_add_plugin(smoothness KIND metric SOURCES plugin.cpp LINK_LIBS evtol::metrics_common)
