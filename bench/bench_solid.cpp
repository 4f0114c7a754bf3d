// NOSB-PD solid: cost of SolidModel::step on the cantilever-type body (a 5:1 beam, clamped
// support layer behind the root, parabolic end load; linear elastic, plane stress, Gaussian
// influence, horizon 3.015 dx, stabilisation on) at about 1e4, 1e5 and 1e6 particles, for the
// first- and second-order correspondence kinematics. Counters (per second of wall time):
//   particle_steps  particles x steps
//   bond_pairs      bond (pair) interactions: every directed bond is visited once by the
//                   deformation-gradient pass and once by the force pass of a step; the
//                   counter is bonds x steps (one visit per pass, per bond)
//   ns_per_particle_step  wall time per particle-step [ns] (flat across sizes = no cache
//                   cliff or super-linear cost)
// The thread count is OMP_NUM_THREADS; compare =1 and =2 one after the other on the same machine:
//
//   OMP_NUM_THREADS=1 build/release/bench/bench_solid --benchmark_counters_tabular=true
//   OMP_NUM_THREADS=2 build/release/bench/bench_solid --benchmark_counters_tabular=true
//
// BM_SolidCantileverFirstOrderBodyOrder/N/K compares the memory order of the body (first
// order): K = 0 columns (as above), 1 Z-order (core::morton_order over cells of dx, what
// solid_case.cpp does with a case's body), 2 the fill order (rows, x fastest).
#include "fsi/core/geometry.hpp"
#include "fsi/solid/solid_case.hpp"
#include "fsi/solid/solid_model.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>

using namespace fsi::solid;

namespace {

// Beam [0, 5 h] x [-h/2, h/2] with a support layer [-3 delta, 0) held at u = 0, h chosen so
// that the body has about `target` particles at dx = 0.01 m.
enum class BodyOrder { columns = 0, z_order = 1, rows = 2 };

std::unique_ptr<SolidModel> make_cantilever(double target, Kinematics kinematics,
                                            BodyOrder order = BodyOrder::columns) {
    const double dx = 0.01;
    const int rows = static_cast<int>(std::lround(std::sqrt(target / 5.0)));
    const double depth = rows * dx;
    const double horizon = 3.015 * dx;
    const double support = 3.0 * std::ceil(horizon / dx) * dx;
    std::vector<Vec> x =
        fsi::core::fill_box(Vec(-support, -0.5 * depth), Vec(5.0 * depth, 0.5 * depth), dx);
    // Neighbour order along the beam: columns (x outer, y inner), so that the neighbours of a
    // particle lie within a few columns (~7 x rows particles) instead of a few rows of the
    // long side (fill_box runs x fastest).
    if (order == BodyOrder::columns) {
        std::sort(x.begin(), x.end(), [](const Vec& a, const Vec& b) {
            return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
        });
    } else if (order == BodyOrder::z_order) {
        z_order_body(x, dx);
    }
    std::vector<double> v(x.size(), dx * dx);
    SolidParameters p;
    p.density = 2400.0;
    p.youngs_modulus = 22e9;
    p.poisson_ratio = 0.3;
    p.plane = PlaneModel::plane_stress;
    p.horizon = horizon;
    p.influence = Influence::gaussian;
    p.kinematics = kinematics;
    p.stabilisation = 1.0;
    p.damping = 1000.0;
    auto model = std::make_unique<SolidModel>(std::move(x), std::move(v), dx, p);
    const auto X = model->reference_positions();
    std::vector<Index> clamped, loaded;
    std::vector<Vec> forces;
    const double end = 5.0 * depth - dx;
    for (Index i = 0; i < model->size(); ++i) {
        if (X[i][0] < 0.0) {
            clamped.push_back(i);
        } else if (X[i][0] > end) {
            loaded.push_back(i);
            const double s = 2.0 * X[i][1] / depth;
            forces.push_back(Vec(0.0, -1e5 * (1.0 - s * s) * dx / depth));
        }
    }
    model->add_velocity_region(clamped, Vec::Zero(), 0.0);
    model->add_load(loaded, forces, 1e-3);
    return model;
}

void run(benchmark::State& state, Kinematics kinematics, BodyOrder order = BodyOrder::columns) {
    const auto model = make_cantilever(static_cast<double>(state.range(0)), kinematics, order);
    const double dt = 0.8 * model->stable_time_step();
    model->step(dt); // first touch of every array outside the timed loop
    for (auto _ : state) {
        model->step(dt);
    }
    const double steps = static_cast<double>(state.iterations());
    const double n = static_cast<double>(model->size());
    const double bonds = static_cast<double>(model->bonds().bond_count());
    state.counters["particles"] = n;
    state.counters["bonds_per_particle"] = bonds / n;
    state.counters["particle_steps"] = benchmark::Counter(n * steps, benchmark::Counter::kIsRate);
    state.counters["bond_pairs"] = benchmark::Counter(bonds * steps, benchmark::Counter::kIsRate);
    state.counters["ns_per_particle_step"] = benchmark::Counter(
        n * steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_SolidCantileverFirstOrder(benchmark::State& state) {
    run(state, Kinematics::first_order);
}
void BM_SolidCantileverSecondOrder(benchmark::State& state) {
    run(state, Kinematics::second_order);
}

void BM_SolidCantileverFirstOrderBodyOrder(benchmark::State& state) {
    run(state, Kinematics::first_order, static_cast<BodyOrder>(state.range(1)));
}

} // namespace

// Fixed iteration counts so that the 1e6-particle body (about 28 million bonds, ~3 GB) runs a
// bounded number of steps: about 1e7 particle-steps per size.
#define FSI_SOLID_SIZES(bench)                                                                     \
    BENCHMARK(bench)->Arg(10000)->Iterations(1000)->Unit(benchmark::kMillisecond)->UseRealTime();  \
    BENCHMARK(bench)->Arg(100000)->Iterations(100)->Unit(benchmark::kMillisecond)->UseRealTime();  \
    BENCHMARK(bench)->Arg(1000000)->Iterations(10)->Unit(benchmark::kMillisecond)->UseRealTime()

FSI_SOLID_SIZES(BM_SolidCantileverFirstOrder);
FSI_SOLID_SIZES(BM_SolidCantileverSecondOrder);

#define FSI_SOLID_ORDER(size, iterations, order)                                                   \
    BENCHMARK(BM_SolidCantileverFirstOrderBodyOrder)                                               \
        ->Args({size, order})                                                                      \
        ->Iterations(iterations)                                                                   \
        ->Unit(benchmark::kMillisecond)                                                            \
        ->UseRealTime()
FSI_SOLID_ORDER(10000, 1000, 0);
FSI_SOLID_ORDER(10000, 1000, 1);
FSI_SOLID_ORDER(10000, 1000, 2);
FSI_SOLID_ORDER(100000, 100, 0);
FSI_SOLID_ORDER(100000, 100, 1);
FSI_SOLID_ORDER(100000, 100, 2);
FSI_SOLID_ORDER(1000000, 10, 0);
FSI_SOLID_ORDER(1000000, 10, 1);
FSI_SOLID_ORDER(1000000, 10, 2);
