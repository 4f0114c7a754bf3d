// Checks of the driven free body: translation (4), rotation (5), energy (6), windows (7).
//
// The kit applies to each point the force of a rigid motion, f_s = rho V_s a_s (a_s the
// acceleration of the rigid motion at the point): a free body's internal forces vanish in a
// rigid motion, so every conforming solid must then move rigidly.
#include "fsi/conformance/kit.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace fsi::conformance {
namespace {

using core::Vec;
using coupling::Advanced;
using coupling::InterfaceDescription;

// Translation: a = (0.3, -0.2) m/s^2 for 10 windows of 1e-3 s.
const Vec kAcceleration(0.3, -0.2);
const std::vector<double> kTranslationWindows(10, 1e-3);
// Uneven windows: each length honoured.
const std::vector<double> kUnevenWindows{1e-3, 2.5e-4, 1e-3, 2.5e-4};
// Rotation: alpha = 1 rad/s^2 about the centroid, from rest, 10 windows of 1e-4 s.
constexpr double kAngularAcceleration = 1.0;
const std::vector<double> kRotationWindows(10, 1e-4);
// Relative tolerance of the rigid translation and of the energy balance: a rigid motion under
// exactly its forces is integrated to round-off by any consistent time integrator.
constexpr double kRigidTolerance = 1e-6;
// Rotation: the forces are point-sampled, a solid that spreads them with its own shape
// functions (or a particle solid's lattice) deviates from the rigid rotation at that
// sampling's order; 1 % of the largest displacement leaves room for it, not for a wrong moment.
constexpr double kRotationTolerance = 1e-2;
// t of an Advanced against t_begin + dt_window, relative to the window.
constexpr double kClockTolerance = 1e-9;

ForceLaw translation_law(double density) {
    return [density](const InterfaceDescription& points, const Advanced&) {
        std::vector<Vec> f(points.size());
        for (std::size_t s = 0; s < points.size(); ++s) {
            f[s] = density * points.volumes[s] * kAcceleration;
        }
        return f;
    };
}

Vec centroid(const InterfaceDescription& points) {
    Vec sum = Vec::Zero();
    double volume = 0.0;
    for (std::size_t s = 0; s < points.size(); ++s) {
        sum += points.volumes[s] * points.reference_positions[s];
        volume += points.volumes[s];
    }
    return sum / volume;
}

// Largest error of the reported state against x = X + a t^2/2, v = a t, acceleration a,
// relative to |a| t^2/2, |a| t, |a|; explanation of the worst one.
double translation_error(const DrivenRun& run, std::string& worst) {
    double largest = 0.0;
    double t = 0.0;
    const double a = kAcceleration.norm();
    for (const WindowRecord& w : run.windows) {
        t = w.t_begin + w.dt;
        const auto& data = w.advanced().data;
        for (std::size_t s = 0; s < run.points.size(); ++s) {
            const Vec x = run.points.reference_positions[s] + 0.5 * t * t * kAcceleration;
            const double errors[] = {(data.positions[s] - x).norm() / (0.5 * a * t * t),
                                     (data.velocities[s] - t * kAcceleration).norm() / (a * t),
                                     (data.accelerations[s] - kAcceleration).norm() / a};
            const char* fields[] = {"position", "velocity", "acceleration"};
            for (int k = 0; k < 3; ++k) {
                if (!(errors[k] <= largest)) {
                    largest = std::isnan(errors[k]) ? INFINITY : errors[k];
                    std::ostringstream what;
                    what << std::setprecision(9) << "window " << w.window << " (t = " << t
                         << " s), point " << run.points.ids[s] << ": " << fields[k] << " ("
                         << (k == 0   ? data.positions[s]
                             : k == 1 ? data.velocities[s]
                                      : data.accelerations[s])
                                .transpose()
                         << "), expected ("
                         << (k == 0   ? x
                             : k == 1 ? Vec(t * kAcceleration)
                                      : kAcceleration)
                                .transpose()
                         << ")";
                    worst = what.str();
                }
            }
        }
    }
    return largest;
}

// Windows echoed, t = t_begin + dt, substeps >= 1; empty if all hold.
std::string window_problem(const DrivenRun& run) {
    for (const WindowRecord& w : run.windows) {
        const Advanced& a = w.advanced();
        std::ostringstream what;
        what << std::setprecision(17);
        if (w.answer.window != w.window) {
            what << "the Advanced answering window " << w.window << " carries window "
                 << w.answer.window;
        } else if (std::abs(a.t - (w.t_begin + w.dt)) > kClockTolerance * w.dt) {
            what << "the Advanced of window " << w.window << " reports t = " << a.t
                 << " s, expected t_begin + dt_window = " << w.t_begin + w.dt << " s";
        } else if (a.substeps < 1) {
            what << "the Advanced of window " << w.window << " reports " << a.substeps
                 << " substeps, expected >= 1";
        } else {
            continue;
        }
        return what.str();
    }
    return {};
}

} // namespace

std::optional<std::string> Kit::band_not_whole() const {
    const double raster = options_.spacing / 32.0;
    const double depth = body_.largest_depth(raster);
    double body_area = 0.0;
    BodyGeometry dry = body_;
    dry.wetted.reset();
    body_area = dry.wetted_area();
    if (depth + raster <= options_.band_depth && body_.wetted_area() >= body_area * (1 - 1e-12)) {
        return std::nullopt;
    }
    std::ostringstream what;
    what << std::setprecision(4) << "the band region (band depth " << options_.band_depth << " m"
         << (body_.wetted ? ", the wetted box" : "")
         << ") is not the body whole, so forces on the band alone move no body rigidly; give "
         << "a case without a wetted box and --band-depth > " << depth + raster << " m";
    return what.str();
}

void Kit::check_motion() {
    const bool translation = wanted("translation") || wanted("energy");
    if (const auto reason = band_not_whole()) {
        for (const char* name : {"translation", "energy", "windows"}) {
            if (wanted(name)) {
                add(Status::skip, name, *reason);
            }
        }
        return;
    }
    DrivenRun run;
    bool ran = false;
    if (translation) {
        Session session(options_.command, "translation");
        std::vector<RecordEntry> recording;
        session.recording = options_.record ? &recording : nullptr;
        try {
            run = start(session, welcome(kTranslationWindows));
            drive(session, run, kTranslationWindows, translation_law(body_.density));
            session.send(static_cast<std::int64_t>(kTranslationWindows.size()),
                         coupling::Finish{run.windows.back().t_begin + run.windows.back().dt});
            const std::optional<int> status = session.wait_exit(10.0);
            if (!status || !exited_cleanly(*status)) {
                throw CheckFailure("after Finish the solid " +
                                   (status ? describe_status(*status)
                                           : std::string("still ran 10 s later (killed)")) +
                                   ", expected exit 0 (obligation 7)");
            }
            ran = true;
        } catch (const CheckFailure& failure) {
            for (const char* name : {"translation", "energy"}) {
                if (wanted(name)) {
                    add(Status::fail, name, std::string("the translation run: ") + failure.what());
                }
            }
        }
        if (options_.record) {
            write_record(*options_.record, recording);
        }
    }
    if (ran && wanted("translation")) {
        std::string worst;
        const double error = translation_error(run, worst);
        std::ostringstream what;
        what << std::setprecision(3) << "under f = rho V a, a = (0.3, -0.2) m/s^2, 10 windows "
             << "of 1e-3 s: largest error " << error
             << " relative to the rigid motion (tolerance 1e-6; worst: " << worst
             << ") (obligation 5)";
        add(error <= kRigidTolerance ? Status::pass : Status::fail, "translation", what.str());
    }
    if (ran && wanted("energy")) {
        double work = 0.0;
        double worst = 0.0;
        std::ostringstream detail;
        std::vector<Vec> previous = run.initial.data.positions;
        for (const WindowRecord& w : run.windows) {
            const auto& data = w.advanced().data;
            double kinetic = 0.0;
            for (std::size_t s = 0; s < run.points.size(); ++s) {
                work += w.forces[s].dot(data.positions[s] - previous[s]);
                kinetic +=
                    0.5 * body_.density * run.points.volumes[s] * data.velocities[s].squaredNorm();
            }
            previous = data.positions;
            const double error = std::abs(work - kinetic) / std::max(kinetic, 1e-300);
            if (!(error <= worst)) {
                worst = std::isnan(error) ? INFINITY : error;
                detail.str("");
                detail << std::setprecision(9) << "window " << w.window << ": work of the kit's "
                       << "forces " << work << " J/m, kinetic energy at the points " << kinetic
                       << " J/m";
            }
        }
        std::ostringstream what;
        what << std::setprecision(3) << "largest |work - kinetic energy| / kinetic energy " << worst
             << " (tolerance 1e-6; " << detail.str() << ") (obligation 6)";
        add(worst <= kRigidTolerance ? Status::pass : Status::fail, "energy", what.str());
    }
    if (!wanted("windows")) {
        return;
    }
    Session session(options_.command, "windows");
    try {
        DrivenRun uneven = start(session, welcome(kUnevenWindows));
        drive(session, uneven, kUnevenWindows, translation_law(body_.density));
        std::string problem = window_problem(uneven);
        if (problem.empty() && ran) {
            problem = window_problem(run);
        }
        std::string worst;
        const double error = translation_error(uneven, worst);
        if (problem.empty() && !(error <= kRigidTolerance)) {
            std::ostringstream what;
            what << std::setprecision(3) << "windows of 1e-3, 2.5e-4, 1e-3, 2.5e-4 s not "
                 << "honoured: the translation is off by " << error << " relative (" << worst
                 << ")";
            problem = what.str();
        }
        add(problem.empty() ? Status::pass : Status::fail, "windows",
            (problem.empty() ? "windows of 1e-3, 2.5e-4, 1e-3, 2.5e-4 s: every Advanced echoes "
                               "its window, reports t = t_begin + dt_window (1e-9 of the "
                               "window) and >= 1 substep, the motion follows"
                             : problem) +
                " (obligation 7)");
    } catch (const CheckFailure& failure) {
        add(Status::fail, "windows", failure.what());
    }
}

void Kit::check_rotation() {
    if (const auto reason = band_not_whole()) {
        add(Status::skip, "rotation", *reason);
        return;
    }
    Session session(options_.command, "rotation");
    try {
        DrivenRun run = start(session, welcome(kRotationWindows));
        const Vec c = centroid(run.points);
        const double density = body_.density;
        const ForceLaw law = [c, density](const InterfaceDescription& points, const Advanced&) {
            std::vector<Vec> f(points.size());
            for (std::size_t s = 0; s < points.size(); ++s) {
                const Vec r = points.reference_positions[s] - c;
                f[s] = density * points.volumes[s] * kAngularAcceleration * Vec(-r[1], r[0]);
            }
            return f;
        };
        drive(session, run, kRotationWindows, law);
        double worst_error = 0.0;
        double largest_displacement = 0.0;
        std::size_t worst = 0;
        const WindowRecord& last = run.windows.back();
        const double t = last.t_begin + last.dt;
        const double angle = 0.5 * kAngularAcceleration * t * t;
        const auto& positions = last.advanced().data.positions;
        for (std::size_t s = 0; s < run.points.size(); ++s) {
            const Vec r = run.points.reference_positions[s] - c;
            const Vec expected = c + Vec(std::cos(angle) * r[0] - std::sin(angle) * r[1],
                                         std::sin(angle) * r[0] + std::cos(angle) * r[1]);
            largest_displacement = std::max(largest_displacement,
                                            (expected - run.points.reference_positions[s]).norm());
            const double error = (positions[s] - expected).norm();
            if (!(error <= worst_error)) {
                worst_error = std::isnan(error) ? INFINITY : error;
                worst = s;
            }
        }
        const double relative = worst_error / largest_displacement;
        std::ostringstream what;
        what << std::setprecision(3) << "under f = rho V alpha x r, alpha = 1 rad/s^2 about the "
             << "centroid, 10 windows of 1e-4 s: largest position error " << worst_error
             << " m = " << relative << " of the largest rigid displacement " << largest_displacement
             << " m (point " << run.points.ids[worst]
             << "; tolerance 0.01: the forces are point-sampled) (obligation 5)";
        add(relative <= kRotationTolerance ? Status::pass : Status::fail, "rotation", what.str());
    } catch (const CheckFailure& failure) {
        add(Status::fail, "rotation", failure.what());
    }
}

} // namespace fsi::conformance
