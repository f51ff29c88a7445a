evtol_add_plugin(jerk_limited KIND controller SOURCES jerk_limited.cpp
                 LINK_LIBS evtol::controllers_common)
