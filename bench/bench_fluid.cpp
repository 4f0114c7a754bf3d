// Throughput of the ULPH fluid step on the tall dam break (cases/dam_break_tall.toml) at three
// resolutions a/dx = 20, 40, 80. One iteration = one predictor-corrector step (two rate
// evaluations, two neighbour searches); items = fluid particle-steps.
//   build/<dir>/bench/bench_fluid --benchmark_min_time=2
// Run with OMP_NUM_THREADS=1 and =2 to see the parallel speed-up.
#include "fsi/core/config.hpp"
#include "fsi/fluid/scene.hpp"
#include "fsi/fluid/solver.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

void BM_FluidStepTallDamBreak(benchmark::State& state) {
    const double a = 0.05715;
    const double dx = a / static_cast<double>(state.range(0));
    const std::vector<std::string> overrides = {"fluid.dx=" + std::to_string(dx)};
    const auto config =
        fsi::core::CaseConfig::load(std::filesystem::path(__FILE__).parent_path().parent_path() /
                                        "cases" / "dam_break_tall.toml",
                                    overrides);
    const fsi::fluid::FluidScene scene = fsi::fluid::build_scene(config);
    fsi::fluid::FluidSolver solver(scene.parameters, scene.fluid, scene.walls, scene.motion);
    solver.evaluate_rates();
    const double dt = solver.stable_time_step().value();
    // Let the column start to collapse so that the state is not the lattice.
    for (int k = 0; k < 20; ++k) {
        solver.step(dt);
    }
    for (auto _ : state) {
        solver.step(dt);
    }
    state.SetItemsProcessed(state.iterations() * solver.fluid_count());
    state.counters["fluid_particles"] = solver.fluid_count();
    state.counters["ghosts"] = solver.ghost_count();
}

} // namespace

BENCHMARK(BM_FluidStepTallDamBreak)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
