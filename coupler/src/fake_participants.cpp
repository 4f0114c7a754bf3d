#include "fsi/coupler/fake_participants.hpp"

#include "fsi/core/output.hpp"
#include "fsi/coupling/coupled_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <thread>

namespace fsi::coupler {
namespace {

using coupling::InterfaceData;

void open_exchange_log(std::ofstream& out, const std::filesystem::path& dir) {
    const auto file = dir / "exchange.csv";
    out.open(file);
    if (!out) {
        throw core::Error("cannot write " + file.string());
    }
    out << "direction,window,t,particle,field,component,value\n" << std::setprecision(17);
}

void log_vectors(std::ofstream& out, std::string_view direction, std::int64_t window, double t,
                 std::string_view field, const std::vector<core::Vec>& values) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        for (int d = 0; d < core::kDim; ++d) {
            out << direction << ',' << window << ',' << t << ',' << i << ',' << field << ',' << d
                << ',' << values[i][d] << '\n';
        }
    }
}

void log_scalars(std::ofstream& out, std::string_view direction, std::int64_t window, double t,
                 std::string_view field, const std::vector<double>& values) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        out << direction << ',' << window << ',' << t << ',' << i << ',' << field << ",0,"
            << values[i] << '\n';
    }
}

// Emulated solver work, stalls and failures requested by the case file.
void emulate_work(double seconds) {
    if (seconds > 0.0) {
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    }
}

void apply_test_hooks(const FakeSettings& settings, std::int64_t window, std::string_view program) {
    if (settings.stall_at_window == window) {
        core::log_warning(program, "stalling in window " + std::to_string(window) +
                                       " as requested (stall_at_window)");
        for (;;) {
            std::this_thread::sleep_for(std::chrono::hours(1));
        }
    }
    if (settings.fail_at_window == window) {
        throw core::SimulationError(std::string(program) + ": failing in window " +
                                    std::to_string(window) + " as requested (fail_at_window)");
    }
}

void log_event(std::ofstream& out, std::string_view event, std::int64_t window, double t) {
    out << event << ',' << window << ',' << t << ",0,-,0,0\n";
}

} // namespace

FakeSettings read_fake_settings(const core::ConfigTable& section) {
    FakeSettings settings;
    settings.time_step = section.number_or("time_step", settings.time_step, core::positive("s"));
    settings.work_per_step =
        section.number_or("work_per_step", 0.0, core::in_range(0.0, 10.0, "s"));
    settings.stall_at_window = section.integer_or("stall_at_window", 0, 0, 1'000'000'000);
    settings.fail_at_window = section.integer_or("fail_at_window", 0, 0, 1'000'000'000);
    settings.oversize_at_window = section.integer_or("oversize_at_window", 0, 0, 1'000'000'000);
    settings.protocol_version = static_cast<std::uint32_t>(
        section.integer_or("protocol_version", coupling::kProtocolVersion, 0, 1'000'000));
    settings.dim = static_cast<int>(section.integer_or("dim", core::kDim, 1, 3));
    return settings;
}

core::Vec PrescribedMotion::displacement(double t) const {
    if (kind == Kind::constant_velocity) {
        return velocity * t;
    }
    const double omega = 2.0 * std::numbers::pi * frequency;
    return amplitude * std::sin(omega * t);
}

core::Vec PrescribedMotion::velocity_at(double t) const {
    if (kind == Kind::constant_velocity) {
        return velocity;
    }
    const double omega = 2.0 * std::numbers::pi * frequency;
    return amplitude * (omega * std::cos(omega * t));
}

core::Vec PrescribedMotion::acceleration(double t) const {
    if (kind == Kind::constant_velocity) {
        return core::Vec::Zero();
    }
    const double omega = 2.0 * std::numbers::pi * frequency;
    return amplitude * (-omega * omega * std::sin(omega * t));
}

core::Vec RigidBody::position(const core::Vec& reference) const {
    static_assert(core::kDim == 2, "the free rigid fake solid is two-dimensional");
    const core::Vec r = reference - centroid0;
    return centre + core::Vec(std::cos(angle) * r[0] - std::sin(angle) * r[1],
                              std::sin(angle) * r[0] + std::cos(angle) * r[1]);
}

void RigidBody::advance(double dt) {
    centre += velocity * dt + 0.5 * dt * dt * acceleration;
    velocity += dt * acceleration;
    angle += spin * dt + 0.5 * dt * dt * angular_acceleration;
    spin += dt * angular_acceleration;
}

namespace {

// Cell centres of the one [[solid.body]] box at `spacing` (free_rigid), volume spacing^2.
coupling::InterfaceDescription rigid_points(const core::ConfigTable& section, double spacing,
                                            bool missing_face) {
    const std::vector<core::ConfigTable> bodies = section.tables("body");
    if (bodies.size() != 1) {
        section.fail("body", "motion = \"free_rigid\" needs exactly one [[solid.body]] box");
    }
    const core::Vec lower = bodies[0].vector("lower");
    const core::Vec upper = bodies[0].vector("upper");
    std::array<std::int64_t, 2> cells{};
    for (int d = 0; d < 2; ++d) {
        const double extent = upper[d] - lower[d];
        cells[d] = std::llround(extent / spacing);
        if (cells[d] < 1 || std::abs(cells[d] * spacing - extent) > 1e-9 * extent) {
            bodies[0].fail("upper", "the box's sides must be positive multiples of " +
                                        std::to_string(spacing) + " m (solid.spacing)");
        }
    }
    coupling::InterfaceDescription points;
    for (std::int64_t i = missing_face ? 1 : 0; i < cells[0]; ++i) {
        for (std::int64_t j = 0; j < cells[1]; ++j) {
            points.ids.push_back(1000 + i * cells[1] + j);
            points.reference_positions.push_back(
                lower +
                spacing * core::Vec(static_cast<double>(i) + 0.5, static_cast<double>(j) + 0.5));
            points.volumes.push_back(spacing * spacing);
        }
    }
    return points;
}

RigidBody make_rigid_body(const coupling::InterfaceDescription& points, double density) {
    RigidBody body;
    core::Vec moment = core::Vec::Zero();
    for (std::size_t s = 0; s < points.size(); ++s) {
        body.mass += density * points.volumes[s];
        moment += density * points.volumes[s] * points.reference_positions[s];
    }
    body.centroid0 = moment / body.mass;
    body.centre = body.centroid0;
    for (std::size_t s = 0; s < points.size(); ++s) {
        body.inertia += density * points.volumes[s] *
                        (points.reference_positions[s] - body.centroid0).squaredNorm();
    }
    return body;
}

} // namespace

// ---- fake solid ---------------------------------------------------------------------------

FakeSolid::FakeSolid(const core::ConfigTable& section, std::filesystem::path output_dir)
    : settings_(read_fake_settings(section)), output_dir_(std::move(output_dir)) {
    const std::string motion = section.choice_or("motion", "constant_velocity",
                                                 {"constant_velocity", "sinusoid", "free_rigid"});
    if (motion == "free_rigid") {
        const double spacing = section.number_or("spacing", 0.01, core::positive("m"));
        const std::string broken =
            section.choice_or("broken", "none", {"none", "force_sign", "missing_face"});
        force_sign_ = broken == "force_sign" ? -1.0 : 1.0;
        interface_ = rigid_points(section, spacing, broken == "missing_face");
        rigid_ = make_rigid_body(
            interface_, section.table("material").number("density", core::positive("kg/m^3")));
        return;
    }
    const auto count = section.integer_or("particles", 4, 1, 10'000'000);
    const double spacing = section.number_or("spacing", 0.01, core::positive("m"));
    const core::Vec origin = section.vector_or("origin", core::Vec::Zero());
    if (motion == "constant_velocity") {
        motion_.kind = PrescribedMotion::Kind::constant_velocity;
        motion_.velocity = section.vector_or("velocity", core::Vec::Zero());
    } else {
        motion_.kind = PrescribedMotion::Kind::sinusoid;
        motion_.amplitude = section.vector("amplitude");
        motion_.frequency = section.number("frequency", core::positive("Hz"));
    }
    // A vertical column of particles: a piston face.
    for (std::int64_t i = 0; i < count; ++i) {
        core::Vec x = origin;
        x[core::kDim - 1] += spacing * static_cast<double>(i);
        interface_.ids.push_back(1000 + i);
        interface_.reference_positions.push_back(x);
        interface_.volumes.push_back(std::pow(spacing, core::kDim));
    }
}

coupling::InterfaceDescription FakeSolid::describe() {
    return interface_;
}

void FakeSolid::initialize(const coupling::Welcome& welcome) {
    t_ = welcome.t_begin;
    open_exchange_log(exchange_, output_dir_);
    // What the fluid asked for (the fake's column is prescribed and does not use it).
    const coupling::GhostRequirements& needs = welcome.ghost_requirements;
    std::vector<double> values{needs.spacing, needs.band_depth, static_cast<double>(needs.dim)};
    for (int d = 0; d < core::kDim; ++d) {
        values.push_back(needs.lattice_origin[d]);
    }
    log_scalars(exchange_, "received", 0, t_, "ghost_requirements", values);
}

void FakeSolid::write_interface(InterfaceData& data) {
    const std::size_t n = interface_.size();
    data.positions.resize(n);
    data.velocities.resize(n);
    data.accelerations.resize(n);
    data.forces.clear();
    data.pressures.clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (rigid_) {
            const RigidBody& b = *rigid_;
            const core::Vec x = b.position(interface_.reference_positions[i]);
            const core::Vec r = x - b.centre;
            const core::Vec across(-r[1], r[0]); // z x r
            data.positions[i] = x;
            data.velocities[i] = b.velocity + b.spin * across;
            data.accelerations[i] =
                b.acceleration + b.angular_acceleration * across - b.spin * b.spin * r;
            continue;
        }
        data.positions[i] = interface_.reference_positions[i] + motion_.displacement(t_);
        data.velocities[i] = motion_.velocity_at(t_);
        data.accelerations[i] = motion_.acceleration(t_);
    }
    log_vectors(exchange_, "sent", window_, t_, "position", data.positions);
    log_vectors(exchange_, "sent", window_, t_, "velocity", data.velocities);
    log_vectors(exchange_, "sent", window_, t_, "acceleration", data.accelerations);
    exchange_.flush();
}

void FakeSolid::read_interface(const InterfaceData& data, double t_begin, double) {
    ++window_;
    apply_test_hooks(settings_, window_, "fake_solid");
    log_vectors(exchange_, "received", window_, t_begin, "force", data.forces);
    log_scalars(exchange_, "received", window_, t_begin, "pressure", data.pressures);
    if (rigid_) {
        // Total force and torque about the centre, the arms at the window start.
        core::Vec force = core::Vec::Zero();
        double torque = 0.0;
        for (std::size_t i = 0; i < data.forces.size(); ++i) {
            const core::Vec f = force_sign_ * data.forces[i];
            const core::Vec r =
                rigid_->position(interface_.reference_positions[i]) - rigid_->centre;
            force += f;
            torque += r[0] * f[1] - r[1] * f[0];
        }
        rigid_->acceleration = force / rigid_->mass;
        rigid_->angular_acceleration = torque / rigid_->inertia;
    }
}

void FakeSolid::advance(double t, double dt) {
    emulate_work(settings_.work_per_step);
    if (rigid_) {
        rigid_->advance(dt);
    }
    t_ = t + dt;
}

void FakeSolid::write_output(double t) {
    ++snapshots_;
    log_event(exchange_, "snapshot", window_, t);
}

void FakeSolid::write_probes(double t) {
    log_event(exchange_, "probe", window_, t);
}

// ---- fake fluid ---------------------------------------------------------------------------

FakeFluid::FakeFluid(const core::ConfigTable& section, std::filesystem::path output_dir)
    : settings_(read_fake_settings(section)), output_dir_(std::move(output_dir)) {
    pressure_ = section.number_or("pressure", 1000.0, core::any_number("Pa"));
    pressure_rate_ = section.number_or("pressure_rate", 0.0, core::any_number("Pa/s"));
    available_energy_ = section.number_or("available_energy", 0.0, core::non_negative("J/m"));
    requirements_.spacing = section.number_or("ghost_spacing", 0.01, core::positive("m"));
    requirements_.band_depth =
        section.number_or("band_depth", 3.6 * requirements_.spacing, core::positive("m"));
    requirements_.lattice_origin = section.vector_or("lattice_origin", core::Vec::Zero());
}

void FakeFluid::initialize(const coupling::Welcome& welcome) {
    solid_ = welcome.solid_interface;
    force_now_.assign(solid_.size(), core::Vec::Zero());
    force_average_.resize(solid_.size());
    open_exchange_log(exchange_, output_dir_);
    (void)welcome;
}

void FakeFluid::write_interface(InterfaceData& data) {
    const std::size_t n = solid_.size();
    data.positions.clear();
    data.velocities.clear();
    data.accelerations.clear();
    data.forces.resize(n);
    data.pressures.resize(n);
    if (force_average_.duration() > 0.0) {
        force_average_.average(data.forces);
    } else { // window 0: the load at t_begin
        for (std::size_t i = 0; i < n; ++i) {
            data.forces[i] = core::Vec::Zero();
            data.forces[i][0] = pressure(0.0) * std::sqrt(solid_.volumes[i]);
        }
    }
    const double p = duration_ > 0.0 ? pressure_sum_ / duration_ : pressure(0.0);
    std::fill(data.pressures.begin(), data.pressures.end(), p);
    if (settings_.oversize_at_window > 0 && window_ >= settings_.oversize_at_window) {
        data.forces.resize(100 * n, core::Vec::Zero()); // a broken peer (test hook)
        data.pressures.resize(100 * n, p);
    }
    log_vectors(exchange_, "sent", window_, 0.0, "force", data.forces);
    log_scalars(exchange_, "sent", window_, 0.0, "pressure", data.pressures);
    exchange_.flush();
}

void FakeFluid::read_interface(const InterfaceData& data, double t_begin, double) {
    ++window_;
    apply_test_hooks(settings_, window_, "fake_fluid");
    log_vectors(exchange_, "received", window_, t_begin, "position", data.positions);
    log_vectors(exchange_, "received", window_, t_begin, "velocity", data.velocities);
    log_vectors(exchange_, "received", window_, t_begin, "acceleration", data.accelerations);
    force_average_.reset();
    pressure_sum_ = 0.0;
    duration_ = 0.0;
}

void FakeFluid::advance(double t, double dt) {
    emulate_work(settings_.work_per_step);
    // p is linear in t: its value at the substep midpoint is its exact substep average.
    const double p = pressure(t + 0.5 * dt);
    for (std::size_t i = 0; i < solid_.size(); ++i) {
        force_now_[i] = core::Vec::Zero();
        force_now_[i][0] = p * std::sqrt(solid_.volumes[i]);
    }
    force_average_.accumulate(force_now_, dt);
    pressure_sum_ += p * dt;
    duration_ += dt;
}

void FakeFluid::write_output(double t) {
    ++snapshots_;
    log_event(exchange_, "snapshot", window_, t);
}

void FakeFluid::write_probes(double t) {
    log_event(exchange_, "probe", window_, t);
}

// ---- program --------------------------------------------------------------------------------

int run_fake_participant(coupling::Role role, int argc, const char* const* argv) {
    const bool fluid = role == coupling::Role::fluid;
    const std::string program = fluid ? "fake_fluid" : "fake_solid";
    const core::RunOptions run = core::parse_command_line(
        argc, argv, program,
        fluid ? "Fake fluid participant: prescribed interface load (tests, debugging)"
              : "Fake solid participant: prescribed interface motion (tests, debugging)");
    const core::CaseConfig config = core::CaseConfig::load(run.case_file, run.overrides);
    const core::ConfigTable root = config.root();
    (void)core::read_case_header(root);
    const core::ConfigTable section = root.table(fluid ? "fluid" : "solid");
    std::unique_ptr<coupling::SolverAdapter> adapter;
    FakeSettings settings;
    if (fluid) {
        auto fake = std::make_unique<FakeFluid>(section, run.output_dir);
        settings = fake->settings();
        adapter = std::move(fake);
    } else {
        auto fake = std::make_unique<FakeSolid>(section, run.output_dir);
        settings = fake->settings();
        adapter = std::move(fake);
    }
    config.check_all_keys_used({fluid ? "solid" : "fluid", "coupling"});
    if (run.coupler_endpoint.empty()) {
        throw core::ConfigError(program + " runs only coupled: pass --coupler ENDPOINT (e.g. "
                                          "tcp://localhost:5555)");
    }
    core::prepare_output_directory(run.output_dir, run.force);
    core::write_text_file(run.output_dir / "config.resolved.toml", config.resolved_toml());

    coupling::CoupledRunOptions options;
    options.endpoint = run.coupler_endpoint;
    options.keys_dir = run.keys_dir;
    options.role = role;
    options.solver_name = program;
    options.quiet = run.quiet;
    options.protocol_version = settings.protocol_version;
    options.dim = settings.dim;
    const coupling::CoupledRunSummary summary = coupling::run_coupled(*adapter, options);
    core::log_info(program, "finished at t = " + std::to_string(summary.t_end) + " s after " +
                                std::to_string(summary.windows) + " windows, " +
                                std::to_string(summary.substeps) + " substeps");
    return 0;
}

} // namespace fsi::coupler
