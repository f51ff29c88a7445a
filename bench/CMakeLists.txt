# Benchmarks (not tests). bench_euler_residual times our residual kernel and steps on a mesh;
# bench/euler_vs_openfoam runs it beside OpenFOAM's rhoCentralFoam on the same mesh.
add_executable(bench_euler_residual euler_residual.cpp)
target_link_libraries(bench_euler_residual PRIVATE evtol::engine)
evtol_set_warnings(bench_euler_residual)
