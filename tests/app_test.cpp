// The agglo app's own helpers (agglo_app): what its commands parse before the engine runs.

#include "agglo/camera_argument.hpp"

#include <agglo/core/error.hpp>

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

TEST_CASE("app: --camera takes seven numbers, and names what is wrong") {
    const agglo::Camera camera = agglo::app::parse_camera("1,2,3,0,0.5,-1,45");
    CHECK(camera.eye == glm::vec3(1, 2, 3));
    CHECK(camera.target == glm::vec3(0, 0.5f, -1));
    CHECK(camera.vertical_fov_degrees == 45.0f);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0"),
                         "camera '1,2,3,0,0,0': expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found 6", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0,60,1"), doctest::Contains("found more"),
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,x,0,0,0,60"),
                         "camera '1,2,x,0,0,0,60': 'x' is not a finite number", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,1,1,1,1,1,60"), doctest::Contains("the same point"),
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::app::parse_camera("1,2,3,0,0,0,180"), doctest::Contains("between 0 and 180"),
                         agglo::InputError);
}

TEST_CASE("app: --camera @FILE reads the first line that is not blank or a comment") {
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "agglo_app_test.camera";
    std::string at_path(1, '@');
    at_path += path.string();
    std::ofstream(path) << "# a camera\n\n 1, 2, 3, 0, 0, 0, 50  # eye, target, fov\n";
    const agglo::Camera camera = agglo::app::camera_argument(at_path);
    CHECK(camera.eye == glm::vec3(1, 2, 3));
    CHECK(camera.vertical_fov_degrees == 50.0f);
    std::ofstream(path) << "# nothing\n1,2,3\n";
    CHECK_THROWS_WITH_AS(
        (void)agglo::app::camera_argument(at_path),
        (path.string() + ":2: camera '1,2,3': expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found 3").c_str(),
        agglo::InputError);
    std::filesystem::remove(path);
    CHECK_THROWS_WITH_AS((void)agglo::app::camera_argument(at_path), doctest::Contains("cannot open"),
                         agglo::InputError);
}
