#include "commands.hpp"

#include <cerrno>
#include <fstream>
#include <system_error>

namespace agglo::app {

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
