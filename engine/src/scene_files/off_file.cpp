// Object File Format (.off; Geomview's "OFF" format as CGAL writes it): our own reader, not
// assimp's, because assimp 5.2 silently replaces an out-of-range vertex index by the last
// vertex and cannot read the colour fields CGAL's data files carry.

#include "mesh_file.hpp"

#include <agglo/core/error.hpp>

#include <charconv>
#include <cmath>
#include <vector>

namespace agglo::scene_files {

namespace {

/// The text split into lines of whitespace-separated words, '#' comments and blank lines
/// dropped; each line keeps its 1-based number for messages.
class OffLines {
public:
    OffLines(std::string_view text, const std::string& name) : text_(text), name_(name) {}

    /// The words of the next non-empty line; false at the end of the text.
    bool next(std::vector<std::string_view>& words) {
        while (at_ < text_.size()) {
            std::size_t end = text_.find('\n', at_);
            if (end == std::string_view::npos) end = text_.size();
            std::string_view line = text_.substr(at_, end - at_);
            at_ = end + 1;
            ++line_number_;
            if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
            words.clear();
            std::size_t i = 0;
            while (i < line.size()) {
                while (i < line.size() && is_space(line[i])) ++i;
                const std::size_t start = i;
                while (i < line.size() && !is_space(line[i])) ++i;
                if (i > start) words.push_back(line.substr(start, i - start));
            }
            if (!words.empty()) return true;
        }
        return false;
    }

    InputError error(const std::string& what) const {
        return InputError(name_ + ":" + std::to_string(line_number_) + ": " + what);
    }
    InputError end_error(const std::string& what) const { return InputError(name_ + ": " + what); }

private:
    static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
    std::string_view text_;
    const std::string& name_;
    std::size_t at_ = 0, line_number_ = 0;
};

template <class Number>
bool parse_number(std::string_view word, Number& value) {
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    return ec == std::errc{} && end == word.data() + word.size();
}

} // namespace

Scene parse_off(std::string_view text, const std::string& name) {
    OffLines lines(text, name);
    std::vector<std::string_view> words;
    if (!lines.next(words)) throw lines.end_error("empty file");
    // The keyword: OFF with the optional prefixes of per-vertex colours (C), normals (N) and
    // texture coordinates (ST); the counts may follow on the same line.
    const std::string keyword(words[0]);
    if (keyword.ends_with("OFF")) {
        const std::string prefix = keyword.substr(0, keyword.size() - 3);
        if (prefix != "" && prefix != "C" && prefix != "N" && prefix != "CN" && prefix != "ST" && prefix != "STC" &&
            prefix != "STN" && prefix != "STCN")
            throw lines.error("'" + std::string(keyword) +
                              "' is not a 3D OFF variant (OFF, COFF, NOFF, CNOFF, STOFF...)");
        if (words.size() > 1 && words[1] == "BINARY") throw lines.error("binary OFF is not supported");
        if (words.size() > 1) words.erase(words.begin());
        else if (!lines.next(words)) throw lines.end_error("the file ends before the counts line");
    }
    std::size_t vertex_count = 0, face_count = 0;
    if (words.size() < 2 || !parse_number(words[0], vertex_count) || !parse_number(words[1], face_count))
        throw lines.error("expected the counts 'VERTICES FACES [EDGES]'");
    // Every vertex line has at least 6 characters and every face line 8: counts beyond what the
    // text can hold are refused before anything is allocated.
    if (vertex_count > text.size() / 6 + 1 || face_count > text.size() / 8 + 1)
        throw lines.error(std::to_string(vertex_count) + " vertices and " + std::to_string(face_count) +
                          " faces cannot fit in " + std::to_string(text.size()) + " bytes");

    std::vector<glm::vec3> vertices(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) {
        if (!lines.next(words))
            throw lines.end_error("expected " + std::to_string(vertex_count) + " vertices, the file ends after " +
                                  std::to_string(v));
        if (words.size() < 3) throw lines.error("vertex " + std::to_string(v) + ": expected 3 coordinates");
        for (int axis = 0; axis < 3; ++axis) {
            float value = 0;
            const char* axis_name = axis == 0 ? "x" : axis == 1 ? "y" : "z";
            if (!parse_number(words[std::size_t(axis)], value))
                throw lines.error("vertex " + std::to_string(v) + ": " + axis_name + " '" +
                                  std::string(words[std::size_t(axis)]) + "' is not a number");
            if (!std::isfinite(value))
                throw lines.error("vertex " + std::to_string(v) + ": " + axis_name + " is " +
                                  (std::isnan(value) ? "NaN" : "infinite"));
            vertices[v][axis] = value;
        }
    }

    Scene scene{name, {}};
    for (std::size_t f = 0; f < face_count; ++f) {
        if (!lines.next(words))
            throw lines.end_error("expected " + std::to_string(face_count) + " faces, the file ends after " +
                                  std::to_string(f));
        std::size_t corners = 0;
        if (!parse_number(words[0], corners))
            throw lines.error("face " + std::to_string(f) + ": '" + std::string(words[0]) + "' is not a vertex count");
        if (corners < 3)
            throw lines.error("face " + std::to_string(f) + ": " + std::to_string(corners) +
                              " vertices, at least 3 expected");
        if (words.size() - 1 < corners)
            throw lines.error("face " + std::to_string(f) + ": " + std::to_string(corners) +
                              " vertex indices expected, " + std::to_string(words.size() - 1) + " found");
        if (scene.triangles.size() + (corners - 2) > max_scene_triangles)
            throw lines.error("more than the limit of " + std::to_string(max_scene_triangles) + " triangles");
        auto corner = [&](std::size_t k) {
            std::size_t index = 0;
            if (!parse_number(words[1 + k], index) || index >= vertex_count)
                throw lines.error("face " + std::to_string(f) + ": vertex index '" + std::string(words[1 + k]) +
                                  "' is not an integer from 0 to " + std::to_string(vertex_count) + " - 1");
            return vertices[index];
        };
        const glm::vec3 first = corner(0);
        glm::vec3 previous = corner(1);
        for (std::size_t k = 2; k < corners; ++k) { // a fan: faces are convex in OFF
            const glm::vec3 next = corner(k);
            scene.triangles.push_back({first, previous, next});
            previous = next;
        }
    }
    if (scene.triangles.empty()) throw lines.end_error("no triangles");
    return scene;
}

} // namespace agglo::scene_files
