#pragma once
// Pixel statistics for the drawing tests.
#include <algorithm>
#include <cstdlib>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tp::report::testing {

// Pixels within `radius` (a square) of `at` whose BGR colour is within `tol` of `colour`.
inline int CountColour(const cv::Mat& img, cv::Point at, int radius, const cv::Scalar& colour, int tol = 40) {
  int n = 0;
  for (int y = std::max(0, at.y - radius); y <= std::min(img.rows - 1, at.y + radius); ++y) {
    for (int x = std::max(0, at.x - radius); x <= std::min(img.cols - 1, at.x + radius); ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - colour[0]) <= tol && std::abs(p[1] - colour[1]) <= tol &&
          std::abs(p[2] - colour[2]) <= tol)
        ++n;
    }
  }
  return n;
}

// Share of pixels that are not (nearly) white.
inline double NonWhiteShare(const cv::Mat& img) {
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  return static_cast<double>(cv::countNonZero(grey < 245)) / static_cast<double>(grey.total());
}

}  // namespace tp::report::testing
