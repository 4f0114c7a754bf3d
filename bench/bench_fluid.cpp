// Throughput of the ULPH fluid step on the tall dam break (cases/dam_break_tall.toml) at
// about 10^4, 10^5 and 10^6 fluid particles (a/dx = 71, 224, 707; 2 (a/dx)^2 particles).
// One iteration = one predictor-corrector step (two rate evaluations = two force passes);
// BM_FluidStepTallDamBreakVerlet: one velocity Verlet step (one evaluation).
// Second argument: 1 = the fluid arrays reordered along the Z-order curve after the warm-up
// (FluidModel::sort_particles, what the solver does every sort_interval steps), 0 = left in
// the lattice's row-major order with sorting off (the order of a solver without sorting at
// the start of a run; later in a run the arrays only lose locality).
// Counters (rates per second of wall time):
//   items_per_second  fluid particle-steps,
//   pairs_per_second  pair evaluations per force pass: the pairs of the fluid particles
//                     within the support (fluid-fluid counted from both ends, fluid-ghost
//                     once) x the rate evaluations (force passes) of each step,
//   ns_per_particle_step, pairs_per_particle (within the support), entries_per_particle (the
//   list entries the passes compute: the Verlet candidates, those beyond the support with
//   weight 0), searches_per_step (cell-list searches; the other evaluations reuse the Verlet
//   candidates).
//   OMP_NUM_THREADS=1 build/<dir>/bench/bench_fluid --benchmark_repetitions=3
//   OMP_NUM_THREADS=2 build/<dir>/bench/bench_fluid --benchmark_repetitions=3
#include "fsi/core/config.hpp"
#include "fsi/fluid/fluid_case.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

namespace {

void fluid_step_tall_dam_break(benchmark::State& state, fsi::fluid::TimeIntegrator integrator) {
    const double a = 0.05715;
    const double dx = a / static_cast<double>(state.range(0));
    const std::vector<std::string> overrides = {"fluid.dx=" + std::to_string(dx)};
    const auto config =
        fsi::core::CaseConfig::load(std::filesystem::path(__FILE__).parent_path().parent_path() /
                                        "cases" / "dam_break_tall.toml",
                                    overrides);
    const fsi::fluid::FluidCase scene = fsi::fluid::build_fluid_case(config);
    const bool sorted = state.range(1) != 0;
    fsi::fluid::FluidParameters parameters = scene.parameters;
    parameters.integrator = integrator;
    if (!sorted) {
        parameters.sort_interval = 0;
    }
    fsi::fluid::FluidModel solver(parameters, scene.fluid, scene.walls, scene.motion);
    solver.evaluate_rates();
    const double dt = solver.stable_time_step().value();
    // Let the column start to collapse so that the state is not the lattice (fewer steps for
    // the largest set, whose setup would otherwise dominate).
    const int warm_up = solver.fluid_count() > 500000 ? 4 : 20;
    for (int k = 0; k < warm_up; ++k) {
        solver.step(dt);
    }
    if (sorted) {
        solver.sort_particles();
        solver.step(dt); // the search after the reordering, outside the timed steps
    }
    const std::int64_t searches_before = solver.neighbour_search_count();
    std::int64_t pairs = 0;
    std::int64_t entries = 0;
    const std::int64_t evaluations_before = solver.evaluation_count();
    for (auto _ : state) {
        const std::int64_t evaluations = solver.evaluation_count();
        solver.step(dt);
        // The pairs within the support (the lists also hold the candidates beyond it, with
        // weight 0, which the passes compute as well: entries_per_particle).
        const auto counts = solver.support_counts();
        const auto within =
            std::accumulate(counts.begin(), counts.begin() + solver.fluid_count(), std::int64_t{0});
        pairs += (solver.evaluation_count() - evaluations) * within;
        entries += (solver.evaluation_count() - evaluations) *
                   static_cast<std::int64_t>(solver.neighbour_list().offsets[solver.fluid_count()]);
    }
    const double steps = static_cast<double>(state.iterations());
    const double particle_steps = steps * static_cast<double>(solver.fluid_count());
    state.SetItemsProcessed(state.iterations() * solver.fluid_count());
    state.counters["fluid_particles"] = static_cast<double>(solver.fluid_count());
    state.counters["ghosts"] = static_cast<double>(solver.ghost_count());
    state.counters["pairs_per_second"] =
        benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kIsRate);
    state.counters["pairs_per_particle"] =
        static_cast<double>(pairs) /
        (static_cast<double>(solver.evaluation_count() - evaluations_before) *
         static_cast<double>(solver.fluid_count()));
    state.counters["entries_per_particle"] =
        static_cast<double>(entries) /
        (static_cast<double>(solver.evaluation_count() - evaluations_before) *
         static_cast<double>(solver.fluid_count()));
    state.counters["ns_per_particle_step"] = benchmark::Counter(
        1e-9 * particle_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["sorts"] = static_cast<double>(solver.sort_count());
    state.counters["evaluations_per_step"] =
        static_cast<double>(solver.evaluation_count() - evaluations_before) / steps;
    state.counters["searches_per_step"] =
        static_cast<double>(solver.neighbour_search_count() - searches_before) / steps;
}

void BM_FluidStepTallDamBreak(benchmark::State& state) {
    fluid_step_tall_dam_break(state, fsi::fluid::TimeIntegrator::predictor_corrector);
}

void BM_FluidStepTallDamBreakVerlet(benchmark::State& state) {
    fluid_step_tall_dam_break(state, fsi::fluid::TimeIntegrator::velocity_verlet);
}

} // namespace

// Fixed step counts, so that the timed steps of the sorted and unsorted variants contain the
// same share of neighbour searches (one every few steps) even when a loaded machine gives a
// benchmark little wall time.
BENCHMARK(BM_FluidStepTallDamBreak)
    ->ArgsProduct({{71}, {0, 1}})
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_FluidStepTallDamBreak)
    ->ArgsProduct({{224}, {0, 1}})
    ->Iterations(12)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_FluidStepTallDamBreak)
    ->ArgsProduct({{707}, {0, 1}})
    ->Iterations(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The same steps with velocity Verlet (fluid.integrator = "verlet": one rate evaluation per
// step, plus one after each density filter or guard event).
BENCHMARK(BM_FluidStepTallDamBreakVerlet)
    ->ArgsProduct({{71, 224}, {1}})
    ->Iterations(24)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
