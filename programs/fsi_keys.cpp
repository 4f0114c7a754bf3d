// fsi_keys DIR [--force]: make the CURVE key pairs of a secured coupled run over tcp://
// (coupler, fluid, solid; secret files 0600). See coupling/include/fsi/coupling/curve_keys.hpp
// for what each host needs, docs/coupling.md §5 for the commands. Exit codes: docs/programs.md.
#include "fsi/core/error.hpp"
#include "fsi/core/program.hpp"
#include "fsi/coupling/curve_keys.hpp"
#include "fsi/coupling/messages.hpp"

#include <cstring>
#include <iostream>

int main(int argc, char** argv) {
    return fsi::core::run_program("fsi_keys", "fsi_keys", [&] {
        const char* usage = "usage: fsi_keys DIR [--force]   (makes DIR/{coupler,fluid,solid}"
                            ".{public,secret}; existing keys are kept unless --force)";
        if (argc >= 2 && std::strcmp(argv[1], "--help") == 0) {
            std::cout << usage << "\n";
            return 0;
        }
        if (argc < 2 || argc > 3 || argv[1][0] == '-' ||
            (argc == 3 && std::strcmp(argv[2], "--force") != 0)) {
            throw fsi::core::ConfigError(usage);
        }
        const std::filesystem::path directory = argv[1];
        const bool force = argc == 3;
        for (const char* name : {"coupler", "fluid", "solid"}) {
            fsi::coupling::write_curve_key_pair(directory, name,
                                                fsi::coupling::generate_curve_key_pair(), force);
        }
        std::cout << "[fsi_keys] CURVE keys in " << directory.string()
                  << ": coupler, fluid, solid (.public, .secret 0600).\n"
                  << "  coupler host: coupler.secret coupler.public fluid.public solid.public\n"
                  << "  fluid host:   fluid.secret fluid.public coupler.public\n"
                  << "  solid host:   solid.secret solid.public coupler.public\n";
        return 0;
    });
}
