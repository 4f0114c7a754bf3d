#pragma once
// Stand-ins for the real solvers that speak the coupling protocol with prescribed data, for
// tests and for debugging a coupler or a new solver adapter against a known partner:
//
//   fake_solid: a column of interface particles with prescribed motion
//     [solid] particles = 4, spacing = 0.01, origin = [0.0, 0.0],
//             motion = "constant_velocity" (velocity = [vx, vy]) | "sinusoid"
//             (amplitude = [ax, ay], frequency = f [Hz]): x = x0 + A sin(2 pi f t)
//     or a free rigid body that integrates the forces it receives (conformance kit):
//       [solid] motion = "free_rigid", spacing = 0.002 [m], [solid.material] density [kg/m^3],
//       one [[solid.body]] box (lower, upper; sides multiples of spacing): its points are the
//       cell centres of the box at `spacing`, volume spacing^2; translation and rotation about
//       the centroid, exact for forces constant over a window (the torque from the arms at the
//       window start). For the kit's own tests, broken = "force_sign" applies -f and
//       broken = "missing_face" leaves out the points of the face x = lower.x.
//   fake_fluid: a prescribed interface load, pressure p(t) = pressure + pressure_rate * t,
//     force on particle i = p(t) sqrt(V_i) (1, 0, ...) [N per unit depth], window-averaged
//     [fluid] pressure = 1000.0, pressure_rate = 0.0
//     available_energy = 0.0 [J per unit depth]: announced in Hello as the energy it can give
//     the solid (0 = unknown: the coupler's interface-energy check is off)
//     ghost_spacing = 0.01 [m], band_depth = 0.036 [m], lattice_origin = [0, 0]: the ghost
//     requirements it states in Hello (the fake solid logs what its Welcome forwarded)
//
// Both: time_step [s] (their "stable" substep), work_per_step [s] (wall time spent per
// substep, to emulate a real solver), and, for tests of the failure paths, stall_at_window
// (stop answering, forever), fail_at_window (throw, which sends Abort), oversize_at_window (send
// 100 times the data the interface has: a broken peer), protocol_version and
// dim (announce another value in Hello). Each writes every value it sends and receives to
// <output>/exchange.csv at full precision, so tests can compare both sides bit for bit, and
// the times at which the coupled loop asked for a snapshot or a probe row.

#include "fsi/core/config.hpp"
#include "fsi/coupling/solver_adapter.hpp"
#include "fsi/coupling/time_windows.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

namespace fsi::coupler {

struct FakeSettings {
    double time_step = 1e-3;          // [s]
    double work_per_step = 0.0;       // [s] wall time per substep
    std::int64_t stall_at_window = 0; // 0: never
    std::int64_t fail_at_window = 0;  // 0: never
    // A broken peer: from this window on, send 100 times the interface's size of data
    // (oversize_at_window; 0: never). The coupler must refuse it by name.
    std::int64_t oversize_at_window = 0;
    std::uint32_t protocol_version = coupling::kProtocolVersion;
    int dim = core::kDim;
};

// Reads the keys shared by both fakes from their section ([fluid] or [solid]).
FakeSettings read_fake_settings(const core::ConfigTable& section);

// Prescribed kinematics of the fake solid (x0 + v t, or x0 + A sin(omega t)).
struct PrescribedMotion {
    enum class Kind { constant_velocity, sinusoid };
    Kind kind = Kind::constant_velocity;
    core::Vec velocity = core::Vec::Zero();  // [m/s]
    core::Vec amplitude = core::Vec::Zero(); // [m]
    double frequency = 0.0;                  // [Hz]
    core::Vec displacement(double t) const;
    core::Vec velocity_at(double t) const;
    core::Vec acceleration(double t) const;
};

// The fake solid's free rigid body (motion = "free_rigid"): centre c, velocity, angle, spin.
struct RigidBody {
    double mass = 0.0;                                    // [kg/m]
    double inertia = 0.0;                                 // [kg m] about the centroid
    core::Vec centroid0 = core::Vec::Zero();              // reference centroid [m]
    core::Vec centre = core::Vec::Zero();                 // [m]
    core::Vec velocity = core::Vec::Zero();               // [m/s]
    double angle = 0.0;                                   // [rad]
    double spin = 0.0;                                    // [rad/s]
    core::Vec acceleration = core::Vec::Zero();           // F / mass of this window [m/s^2]
    double angular_acceleration = 0.0;                    // torque / inertia [rad/s^2]
    core::Vec position(const core::Vec& reference) const; // of a material point
    void advance(double dt);                              // exact for constant F, torque
};

class FakeSolid : public coupling::SolverAdapter {
  public:
    FakeSolid(const core::ConfigTable& section, std::filesystem::path output_dir);
    coupling::InterfaceDescription describe() override;
    void initialize(const coupling::Welcome& welcome) override;
    void write_interface(coupling::InterfaceData& data) override;
    void read_interface(const coupling::InterfaceData& data, double t_begin,
                        double dt_window) override;
    double stable_time_step() override { return settings_.time_step; }
    void advance(double t, double dt) override;
    void write_output(double t) override;
    void write_probes(double t) override;
    const FakeSettings& settings() const { return settings_; }
    std::int64_t snapshots() const { return snapshots_; }

  private:
    FakeSettings settings_;
    std::filesystem::path output_dir_;
    PrescribedMotion motion_;
    std::optional<RigidBody> rigid_; // motion = "free_rigid"
    double force_sign_ = 1.0;        // broken = "force_sign": -1
    coupling::InterfaceDescription interface_;
    std::ofstream exchange_;
    double t_ = 0.0;
    std::int64_t window_ = 0;
    std::int64_t snapshots_ = 0;
};

class FakeFluid : public coupling::SolverAdapter {
  public:
    FakeFluid(const core::ConfigTable& section, std::filesystem::path output_dir);
    coupling::InterfaceDescription describe() override { return {}; }
    double available_energy() override { return available_energy_; }
    coupling::GhostRequirements ghost_requirements() override { return requirements_; }
    void initialize(const coupling::Welcome& welcome) override;
    void write_interface(coupling::InterfaceData& data) override;
    void read_interface(const coupling::InterfaceData& data, double t_begin,
                        double dt_window) override;
    double stable_time_step() override { return settings_.time_step; }
    void advance(double t, double dt) override;
    void write_output(double t) override;
    void write_probes(double t) override;
    const FakeSettings& settings() const { return settings_; }
    std::int64_t snapshots() const { return snapshots_; }

  private:
    double pressure(double t) const { return pressure_ + pressure_rate_ * t; }
    double available_energy_ = 0.0;            // [J/m] announced in Hello
    coupling::GhostRequirements requirements_; // announced in Hello

    FakeSettings settings_;
    std::filesystem::path output_dir_;
    double pressure_ = 0.0;      // [Pa]
    double pressure_rate_ = 0.0; // [Pa/s]
    coupling::InterfaceDescription solid_;
    std::vector<core::Vec> force_now_;
    coupling::WindowAverage force_average_;
    double pressure_sum_ = 0.0; // integral of p dt over the window
    double duration_ = 0.0;
    std::ofstream exchange_;
    std::int64_t window_ = 0;
    std::int64_t snapshots_ = 0;
};

// The whole program `fake_fluid` / `fake_solid` (same command line as the real solvers;
// --coupler is required). Returns 0 at the end of the run; throws core::ConfigError for a bad
// command line or case, core::Error for a failed run (programs/fake_*.cpp: exit codes).
int run_fake_participant(coupling::Role role, int argc, const char* const* argv);

} // namespace fsi::coupler
