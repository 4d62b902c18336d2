#include "commands.hpp"

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <system_error>

namespace agglo::app {

std::string knobs_text(BuilderKind builder, const ApproximateKnobs& knobs) {
    if (builder == BuilderKind::ploc) return "r=" + std::to_string(knobs.ploc_radius);
    if (builder == BuilderKind::flann) return "c=" + std::to_string(knobs.flann_checks);
    if (builder != BuilderKind::aac) return "";
    char text[64];
    std::snprintf(text, sizeof text, "d=%u e=%g", static_cast<unsigned>(knobs.aac_delta), knobs.aac_epsilon);
    return text;
}

void write_file(const std::string& path, const std::string& text) {
    errno = 0;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) {
        const int error = errno;
        throw InputError(path +
                         ": cannot write: " + (error != 0 ? std::generic_category().message(error) : "unknown reason"));
    }
    out << text;
    out.close();
    if (!out) throw InputError(path + ": write failed");
}

} // namespace agglo::app
