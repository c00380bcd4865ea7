// Between OpenCV's BGR matrices and plot.h's RGB Image. Internal to the plot library.
#pragma once

#include <opencv2/core.hpp>

#include "canyon/plot/plot.h"

namespace canyon::plot {

Image ImageFromBgr(const cv::Mat& bgr);  // CV_8UC3
cv::Mat BgrFromImage(const Image& image);

}  // namespace canyon::plot
