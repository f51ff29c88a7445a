# evtolsim-render-grid: a PNG of a plane cut through a grid (cells coloured by domain), drawn by
# gnuplot (gnuplot-nox, pngcairo) so that no display or ParaView is needed.
add_executable(evtolsim-render-grid render_grid.cpp)
target_link_libraries(evtolsim-render-grid PRIVATE evtol::engine CLI11::CLI11)
evtol_set_warnings(evtolsim-render-grid)
