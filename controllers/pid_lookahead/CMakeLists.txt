evtol_add_plugin(pid_lookahead KIND controller SOURCES pid_lookahead.cpp
                 LINK_LIBS evtol::controllers_common)
