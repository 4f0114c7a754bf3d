// NOSB-PD solid: particle-steps per second of SolidModel::step on a square block with a
// horizon of 3.015 dx (about 28 bonds per particle), stabilisation on, for the first- and
// second-order correspondence kinematics. Counter "particle_steps" is per second of wall time.
// On a shared machine, OMP_NUM_THREADS=1 avoids OpenMP barriers waiting for descheduled threads.
//
//   build/release/bench/bench_solid --benchmark_counters_tabular=true
#include "fsi/core/geometry.hpp"
#include "fsi/solid/solid_model.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace fsi::solid;

namespace {

SolidModel make_block(int particles_per_side, Kinematics kinematics) {
    const double dx = 1.0 / particles_per_side;
    std::vector<Vec> x = fsi::core::fill_box(Vec(0.0, 0.0), Vec(1.0, 1.0), dx);
    std::vector<double> v(x.size(), dx * dx);
    SolidParameters p;
    p.density = 2400.0;
    p.youngs_modulus = 22e9;
    p.poisson_ratio = 0.3;
    p.plane = PlaneModel::plane_stress;
    p.horizon = 3.015 * dx;
    p.influence = Influence::gaussian;
    p.kinematics = kinematics;
    p.stabilisation = 1.0;
    SolidModel model(std::move(x), std::move(v), dx, p);
    std::vector<Vec> velocity(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        velocity[i] = Vec(0.0, 0.1 * std::sin(3.0 * X[0]));
    }
    model.set_initial_velocities(velocity);
    return model;
}

void run(benchmark::State& state, Kinematics kinematics) {
    SolidModel model = make_block(static_cast<int>(state.range(0)), kinematics);
    const double dt = 0.5 * model.stable_time_step();
    for (auto _ : state) {
        model.step(dt);
    }
    state.counters["particles"] = model.size();
    state.counters["bonds_per_particle"] =
        static_cast<double>(model.bonds().bond_count()) / model.size();
    state.counters["particle_steps"] = benchmark::Counter(
        static_cast<double>(model.size()) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
}

void BM_SolidStepFirstOrder(benchmark::State& state) {
    run(state, Kinematics::first_order);
}
void BM_SolidStepSecondOrder(benchmark::State& state) {
    run(state, Kinematics::second_order);
}

} // namespace

BENCHMARK(BM_SolidStepFirstOrder)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SolidStepSecondOrder)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
