// The coupler's run in order: restart state, bind, outputs, handshake, windows; any failure
// aborts the participants (coupler.hpp). The parts are in coupler_impl.hpp's files.

#include "coupler_impl.hpp"

#include <optional>
#include <string>

namespace fsi::coupler {

Coupler::Coupler(CouplerSettings settings, CouplerOptions options)
    : impl_(std::make_unique<Impl>(std::move(settings), std::move(options))) {}

Coupler::~Coupler() = default;

CouplerSummary Coupler::run() {
    try {
        if (impl_->settings.checkpoint_interval > 0 && impl_->options.output_dir.empty()) {
            throw core::ConfigError("coupler: coupling.checkpoint_interval needs an output "
                                    "directory for the checkpoints");
        }
        if (!impl_->options.restart.empty()) {
            impl_->load_restart(); // before anything is bound or written
        }
        impl_->bind();
        if (impl_->options.restart.empty()) {
            impl_->open_windows_csv();
            impl_->open_recording();
        }
        if (!impl_->options.quiet) {
            impl_->log_info("listening on " + impl_->options.bind_endpoint + ": " +
                            std::to_string(impl_->schedule.count()) + " windows of " +
                            std::to_string(impl_->settings.window) + " s, " +
                            std::string(coupling::to_string(impl_->settings.scheme)) + " scheme");
        }
        impl_->handshake();
        return impl_->run_windows();
    } catch (const PeerAborted& error) {
        impl_->abort_all(error.what(), error.origin);
        throw;
    } catch (const std::exception& error) {
        impl_->abort_all(error.what(), std::nullopt);
        throw;
    }
}

} // namespace fsi::coupler
