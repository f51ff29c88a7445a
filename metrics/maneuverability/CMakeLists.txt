# The built-in 'maneuverability' metric evaluator (class in metrics/common, shared with tests and authors).
evtol_add_plugin(maneuverability KIND metric SOURCES plugin.cpp LINK_LIBS evtol::metrics_common)
