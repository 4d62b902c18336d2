#include <agglo/scene/scene.hpp>

namespace agglo {

std::vector<Box> triangle_boxes(std::span<const Triangle> triangles) {
    std::vector<Box> boxes;
    boxes.reserve(triangles.size());
    for (const Triangle& t : triangles) boxes.push_back(bounds(t));
    return boxes;
}

} // namespace agglo
