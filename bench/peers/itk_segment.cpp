// Peer detection pipeline for the benchmarks: ITK (Insight Toolkit 5).
//
// What a competent ITK user writes for bead detection, so `tomodem segment` is
// timed and scored against a second well-known baseline on the same tomogram
// (issue 4; the first is bench/peers/skimage_segment.py). Stock ITK filters
// only, in the order of the textbook marker watershed:
//   read the 8-bit TIFF stack (itk::ImageFileReader + TIFFImageIO)
//   -> optional block mean over K^3 voxels (BinShrinkImageFilter, --downsample K,
//      like `tomodem segment --downsample K`)
//   -> Gaussian smoothing, sigma 1 voxel (SmoothingRecursiveGaussianImageFilter)
//   -> Otsu threshold over the voxels inside the given container (OtsuThresholdImageFilter
//      with a mask: the bright wall and the air outside would dominate the histogram),
//      foreground kept inside the container only
//   -> binary opening with a radius-1 ball, filling of enclosed holes (air bubbles)
//      (BinaryMorphologicalOpeningImageFilter, BinaryFillholeImageFilter; --fill-holes REL fills
//      only holes up to a sphere of REL bead radii via BinaryShapeOpening of the complement,
//      which measured the same on the phantoms)
//   -> exact Euclidean distance map (SignedMaurerDistanceMapImageFilter, inside positive, um)
//   -> markers: h-maxima of the distance with h = 0.15 bead radius (HMaximaImageFilter),
//      their regional maxima (RegionalMaximaImageFilter) labelled by ConnectedComponentImageFilter.
//      h tuned in the peer's favour on the small and medium phantoms at downsample 1 and 2
//      (truth-scored, same h for every run): 0.3 under-segments (blur and threshold widen the
//      necks of touching beads: medium 929/1000 found at downsample 1, 676 at 2), 0.1
//      over-segments (44 false beads on medium), 0.15 found the most beads net of false ones
//   -> MorphologicalWatershedFromMarkersImageFilter on the negated distance, masked to the
//      foreground
//   -> per region centroid and volume (LabelImageToShapeLabelMapFilter), volume-equivalent
//      radius r = (3V / 4 pi)^(1/3), the paper's fit (Tsukahara et al. 2008, Sec. III);
//      regions outside 0.4..2 times the expected bead radius are dropped (wall pieces,
//      specks), the same filter as the scikit-image peer.
// Writes the contract CSV (id,x_um,y_um,z_um,r_um,status) atomically; voxel centres at
// (i+0.5)*s um (CONTRACT.md). Prints the wall time of each stage on stderr as
// "itk_segment: stage NAME SECONDS s". Threads: --threads T sets ITK's global default
// (itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads) before any filter exists.
//
// usage: itk_segment TOMOGRAM.tif OUT.csv --voxel-um S --bead-radius-um R
//                    [--downsample K] [--container C.json] [--threads T]
//                    [--sigma-vox G] [--h-rel H] [--fill-holes all|none|REL]
//   defaults: G = 1 voxel of the working scale, H = 0.15, all enclosed holes filled
// Exit 0 on success, 2 on a bad argument or container file, 1 on an ITK or I/O error.

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "itkBinShrinkImageFilter.h"
#include "itkBinaryBallStructuringElement.h"
#include "itkBinaryFillholeImageFilter.h"
#include "itkBinaryMorphologicalOpeningImageFilter.h"
#include "itkBinaryNotImageFilter.h"
#include "itkBinaryShapeOpeningImageFilter.h"
#include "itkBinaryThresholdImageFilter.h"
#include "itkCastImageFilter.h"
#include "itkConnectedComponentImageFilter.h"
#include "itkHMaximaImageFilter.h"
#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkLabelImageToShapeLabelMapFilter.h"
#include "itkMaskImageFilter.h"
#include "itkMorphologicalWatershedFromMarkersImageFilter.h"
#include "itkMultiThreaderBase.h"
#include "itkOtsuThresholdImageFilter.h"
#include "itkRegionalMaximaImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"
#include "itkTIFFImageIO.h"

namespace {

constexpr unsigned Dim = 3;
using GrayImage = itk::Image<unsigned char, Dim>;
using FloatImage = itk::Image<float, Dim>;
using MaskImage = itk::Image<unsigned char, Dim>;
using LabelImage = itk::Image<unsigned int, Dim>;  // 32-bit labels: no 65,535 cap

struct BadArgument : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Wall-clock stage timer: prints one line per stage on stderr.
class StageTimer {
 public:
  void done(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    std::fprintf(stderr, "itk_segment: stage %s %.3f s\n", name, s);
    total_ += s;
    last_ = now;
  }
  double total() const { return total_; }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  double total_ = 0.0;
};

// The container file is a flat JSON object of numbers and number arrays
// (CONTRACT.md "Container (JSON)"); this reads exactly that, nothing more,
// and names the file and key on any error.
class FlatJson {
 public:
  explicit FlatJson(const std::string& path) : path_(path) {
    std::ifstream in(path);
    if (!in) throw BadArgument("cannot open container file " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    parse();
  }
  std::vector<double> get(const std::string& key, std::size_t n) const {
    auto it = values_.find(key);
    if (it == values_.end()) throw BadArgument(path_ + ": missing key \"" + key + "\"");
    if (it->second.size() != n)
      throw BadArgument(path_ + ": key \"" + key + "\" must have " + std::to_string(n) + " number(s)");
    return it->second;
  }
  double get_or(const std::string& key, double fallback) const {
    auto it = values_.find(key);
    return (it == values_.end() || it->second.size() != 1) ? fallback : it->second[0];
  }

 private:
  void skip_ws() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw BadArgument(path_ + ": " + what + " at character " + std::to_string(pos_));
  }
  void expect(char c) {
    skip_ws();
    if (pos_ >= text_.size() || text_[pos_] != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string parse_string() {
    expect('"');
    std::string s;
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) ++pos_;
      s += text_[pos_++];
    }
    if (pos_ >= text_.size()) fail("unterminated string");
    ++pos_;
    return s;
  }
  double parse_number() {
    skip_ws();
    const char* begin = text_.c_str() + pos_;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin || !std::isfinite(v)) fail("expected a finite number");
    pos_ += static_cast<std::size_t>(end - begin);
    return v;
  }
  // a value we do not need (string, bool, null, nested object): skipped
  void skip_value() {
    skip_ws();
    if (pos_ >= text_.size()) fail("unexpected end");
    const char c = text_[pos_];
    if (c == '"') {
      parse_string();
    } else if (c == '{' || c == '[') {
      int depth = 0;
      bool in_str = false;
      for (; pos_ < text_.size(); ++pos_) {
        const char d = text_[pos_];
        if (in_str) {
          if (d == '\\') ++pos_;
          else if (d == '"') in_str = false;
        } else if (d == '"') {
          in_str = true;
        } else if (d == '{' || d == '[') {
          ++depth;
        } else if ((d == '}' || d == ']') && --depth == 0) {
          ++pos_;
          return;
        }
      }
      fail("unterminated value");
    } else {
      while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '}') ++pos_;
    }
  }
  void parse() {
    expect('{');
    skip_ws();
    if (pos_ < text_.size() && text_[pos_] == '}') return;
    for (;;) {
      const std::string key = parse_string();
      expect(':');
      skip_ws();
      const std::size_t start = pos_;
      if (pos_ < text_.size() && text_[pos_] == '[') {
        ++pos_;
        std::vector<double> v;
        bool numeric = true;
        skip_ws();
        while (pos_ < text_.size() && text_[pos_] != ']') {
          skip_ws();
          const char c = text_[pos_];
          if (c == '-' || c == '+' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) {
            v.push_back(parse_number());
          } else {
            numeric = false;
            break;
          }
          skip_ws();
          if (pos_ < text_.size() && text_[pos_] == ',') ++pos_;
        }
        if (numeric) {
          expect(']');
          values_[key] = v;
        } else {
          pos_ = start;
          skip_value();
        }
      } else if (pos_ < text_.size() &&
                 (text_[pos_] == '-' || std::isdigit(static_cast<unsigned char>(text_[pos_])))) {
        values_[key] = {parse_number()};
      } else {
        skip_value();
      }
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      expect('}');
      return;
    }
  }

  std::string path_, text_;
  std::size_t pos_ = 0;
  std::map<std::string, std::vector<double>> values_;
};

struct Options {
  std::string tomogram, out, container;
  double voxel_um = 0.0, bead_radius_um = 0.0, sigma_vox = 1.0, h_rel = 0.15;
  int downsample = 1, threads = 1;
  // holes filled: "all" enclosed ones (BinaryFillhole), "none", or those up to the
  // volume of a sphere of this many bead radii (a number)
  std::string fill_holes = "all";
};

double parse_positive(const std::string& key, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v <= 0.0)
    throw BadArgument(key + ": expected a positive number, got \"" + text + "\"");
  return v;
}

int parse_count(const std::string& key, const std::string& text) {
  const double v = parse_positive(key, text);
  if (v != std::floor(v) || v > 1024) throw BadArgument(key + ": expected an integer 1..1024, got \"" + text + "\"");
  return static_cast<int>(v);
}

Options parse_args(int argc, char** argv) {
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw BadArgument(a + ": missing value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << "usage: itk_segment TOMOGRAM.tif OUT.csv --voxel-um S --bead-radius-um R\n"
                   "                   [--downsample K] [--container C.json] [--threads T]\n"
                   "                   [--sigma-vox G] [--h-rel H] [--fill-holes all|none|REL]\n";
      std::exit(0);
    } else if (a == "--voxel-um") {
      o.voxel_um = parse_positive(a, value());
    } else if (a == "--bead-radius-um") {
      o.bead_radius_um = parse_positive(a, value());
    } else if (a == "--downsample") {
      o.downsample = parse_count(a, value());
    } else if (a == "--threads") {
      o.threads = parse_count(a, value());
    } else if (a == "--container") {
      o.container = value();
    } else if (a == "--sigma-vox") {
      o.sigma_vox = parse_positive(a, value());
    } else if (a == "--fill-holes") {
      o.fill_holes = value();
      if (o.fill_holes != "all" && o.fill_holes != "none") parse_positive(a, o.fill_holes);
    } else if (a == "--h-rel") {
      o.h_rel = parse_positive(a, value());
    } else if (!a.empty() && a[0] == '-') {
      throw BadArgument("unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) throw BadArgument("expected TOMOGRAM.tif and OUT.csv");
  o.tomogram = positional[0];
  o.out = positional[1];
  if (o.voxel_um <= 0.0) throw BadArgument("--voxel-um is required");
  if (o.bead_radius_um <= 0.0) throw BadArgument("--bead-radius-um is required");
  return o;
}

// The textbook pipeline has no wall model: like the scikit-image peer it is
// given the true container, and keeps voxels inside the cylinder and above
// the bottom plane (or inside the hole's radius). Mask value 1 inside.
MaskImage::Pointer container_mask(const FloatImage* like, const std::string& path) {
  auto mask = MaskImage::New();
  mask->CopyInformation(like);
  mask->SetRegions(like->GetLargestPossibleRegion());
  mask->Allocate();
  if (path.empty()) {
    mask->FillBuffer(1);
    return mask;
  }
  const FlatJson c(path);
  const auto p0 = c.get("axis_point_um", 3);
  auto ax = c.get("axis_dir", 3);
  const double radius = c.get("radius_um", 1)[0];
  const auto b0 = c.get("bottom_point_um", 3);
  const auto bn = c.get("bottom_normal", 3);
  const double hole = c.get_or("hole_radius_um", 0.0);
  const double norm = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
  if (!(norm > 0.0)) throw BadArgument(path + ": axis_dir is the zero vector");
  for (double& a : ax) a /= norm;
  itk::ImageRegionIteratorWithIndex<MaskImage> it(mask, mask->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it) {
    itk::Point<double, Dim> p;
    mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);  // voxel centre, um
    const double d[3] = {p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
    const double along = d[0] * ax[0] + d[1] * ax[1] + d[2] * ax[2];
    const double radial = std::sqrt(std::max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along, 0.0));
    const double height = (p[0] - b0[0]) * bn[0] + (p[1] - b0[1]) * bn[1] + (p[2] - b0[2]) * bn[2];
    it.Set((radial < radius && (height > 0.0 || radial < hole)) ? 1 : 0);
  }
  return mask;
}

int run(const Options& o) {
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(o.threads);
  itk::MultiThreaderBase::SetGlobalMaximumNumberOfThreads(std::max(o.threads, 1));
  StageTimer timer;

  // 1. read; calibration from the command line (the voxel centre convention of
  //    CONTRACT.md: voxel i spans [i s, (i+1) s), centre (i+0.5) s)
  auto reader = itk::ImageFileReader<GrayImage>::New();
  reader->SetImageIO(itk::TIFFImageIO::New());
  reader->SetFileName(o.tomogram);
  reader->Update();
  GrayImage::Pointer gray = reader->GetOutput();
  gray->DisconnectPipeline();
  {
    GrayImage::SpacingType sp;
    GrayImage::PointType org;
    GrayImage::DirectionType dir;
    dir.SetIdentity();
    for (unsigned d = 0; d < Dim; ++d) {
      sp[d] = o.voxel_um;
      org[d] = 0.5 * o.voxel_um;
    }
    gray->SetSpacing(sp);
    gray->SetOrigin(org);
    gray->SetDirection(dir);
  }
  const auto size = gray->GetLargestPossibleRegion().GetSize();
  std::fprintf(stderr, "itk_segment: %lu x %lu x %lu voxels, %d thread(s)\n", static_cast<unsigned long>(size[0]),
               static_cast<unsigned long>(size[1]), static_cast<unsigned long>(size[2]), o.threads);
  timer.done("read");

  // 2. block mean over K^3 voxels (float, so the mean is not rounded)
  auto to_float = itk::CastImageFilter<GrayImage, FloatImage>::New();
  to_float->SetInput(gray);
  to_float->Update();
  FloatImage::Pointer vol = to_float->GetOutput();
  vol->DisconnectPipeline();
  gray = nullptr;
  const double s = o.voxel_um * o.downsample;
  if (o.downsample > 1) {
    for (unsigned d = 0; d < Dim; ++d)
      if (size[d] < static_cast<unsigned long>(o.downsample))
        throw BadArgument("--downsample " + std::to_string(o.downsample) + " exceeds the image size");
    auto shrink = itk::BinShrinkImageFilter<FloatImage, FloatImage>::New();
    shrink->SetInput(vol);
    shrink->SetShrinkFactors(static_cast<unsigned>(o.downsample));
    shrink->Update();
    vol = shrink->GetOutput();
    vol->DisconnectPipeline();
    // block (i) covers input voxels iK..iK+K-1: its centre is (i+0.5) K s
    FloatImage::PointType org;
    for (unsigned d = 0; d < Dim; ++d) org[d] = 0.5 * s;
    vol->SetOrigin(org);
  }
  timer.done("downsample");

  // 3. Gaussian smoothing, sigma in physical units
  auto smooth = itk::SmoothingRecursiveGaussianImageFilter<FloatImage, FloatImage>::New();
  smooth->SetInput(vol);
  smooth->SetSigma(o.sigma_vox * s);
  smooth->Update();
  FloatImage::Pointer smoothed = smooth->GetOutput();
  smoothed->DisconnectPipeline();
  vol = nullptr;
  timer.done("smooth");

  // 4. container mask, Otsu threshold over the voxels inside it, foreground inside only
  MaskImage::Pointer inside = container_mask(smoothed, o.container);
  auto otsu = itk::OtsuThresholdImageFilter<FloatImage, MaskImage, MaskImage>::New();
  otsu->SetInput(smoothed);
  otsu->SetMaskImage(inside);
  otsu->SetMaskValue(1);
  otsu->SetNumberOfHistogramBins(256);
  otsu->Update();
  const double threshold = otsu->GetThreshold();
  auto thresh = itk::BinaryThresholdImageFilter<FloatImage, MaskImage>::New();
  thresh->SetInput(smoothed);
  thresh->SetLowerThreshold(static_cast<float>(std::nextafter(threshold, 1e300)));  // strictly above Otsu
  thresh->SetInsideValue(1);
  thresh->SetOutsideValue(0);
  auto in_container = itk::MaskImageFilter<MaskImage, MaskImage, MaskImage>::New();
  in_container->SetInput(thresh->GetOutput());
  in_container->SetMaskImage(inside);
  in_container->Update();
  MaskImage::Pointer binary = in_container->GetOutput();
  binary->DisconnectPipeline();
  smoothed = nullptr;
  std::fprintf(stderr, "itk_segment: Otsu threshold %.2f\n", threshold);
  timer.done("threshold");

  // 5. clean-up: opening by a radius-1 ball (specks, thin fringes), then fill
  //    enclosed holes (air bubbles inside beads)
  using Ball = itk::BinaryBallStructuringElement<MaskImage::PixelType, Dim>;
  Ball ball;
  ball.SetRadius(1);
  ball.CreateStructuringElement();
  auto opening = itk::BinaryMorphologicalOpeningImageFilter<MaskImage, MaskImage, Ball>::New();
  opening->SetInput(binary);
  opening->SetKernel(ball);
  opening->SetForegroundValue(1);
  opening->SetBackgroundValue(0);
  opening->Update();
  binary = opening->GetOutput();
  binary->DisconnectPipeline();
  if (o.fill_holes == "all") {
    auto fill = itk::BinaryFillholeImageFilter<MaskImage>::New();
    fill->SetInput(binary);
    fill->SetForegroundValue(1);
    fill->SetFullyConnected(true);
    fill->Update();
    binary = fill->GetOutput();
    binary->DisconnectPipeline();
  } else if (o.fill_holes != "none") {
    // fill background components smaller than a sphere of REL bead radii:
    // keep the large background components of the complement, negate back
    const double rel = std::stod(o.fill_holes);
    const double cell = s * s * s;
    auto invert = itk::BinaryNotImageFilter<MaskImage>::New();
    invert->SetInput(binary);
    invert->SetForegroundValue(1);
    invert->SetBackgroundValue(0);
    auto big_bg = itk::BinaryShapeOpeningImageFilter<MaskImage>::New();
    big_bg->SetInput(invert->GetOutput());
    big_bg->SetForegroundValue(1);
    big_bg->SetBackgroundValue(0);
    big_bg->SetAttribute("NumberOfPixels");
    big_bg->SetLambda(4.0 / 3.0 * M_PI * std::pow(rel * o.bead_radius_um, 3) / cell);
    big_bg->SetFullyConnected(false);  // background 6-connected, foreground 26-connected
    auto back = itk::BinaryNotImageFilter<MaskImage>::New();
    back->SetInput(big_bg->GetOutput());
    back->SetForegroundValue(1);
    back->SetBackgroundValue(0);
    back->Update();
    binary = back->GetOutput();
    binary->DisconnectPipeline();
  }
  timer.done("cleanup");

  // 6. exact Euclidean distance map (Maurer et al. 2003), positive inside, um
  auto maurer = itk::SignedMaurerDistanceMapImageFilter<MaskImage, FloatImage>::New();
  maurer->SetInput(binary);
  maurer->SetBackgroundValue(0);
  maurer->SetInsideIsPositive(true);
  maurer->SetSquaredDistance(false);
  maurer->SetUseImageSpacing(true);
  // background to 0: the watershed relief is -distance inside, a flat top outside
  auto clamp = itk::MaskImageFilter<FloatImage, MaskImage, FloatImage>::New();
  clamp->SetInput(maurer->GetOutput());
  clamp->SetMaskImage(binary);
  clamp->Update();
  FloatImage::Pointer dist = clamp->GetOutput();
  dist->DisconnectPipeline();
  timer.done("distance");

  // 7. markers: regional maxima of the h-maxima transform, h = 0.15 bead radius
  //    (see the header), so plateaus and shallow necks give one marker per bead
  auto hmax = itk::HMaximaImageFilter<FloatImage, FloatImage>::New();
  hmax->SetInput(dist);
  hmax->SetHeight(static_cast<float>(o.h_rel * o.bead_radius_um));
  hmax->SetFullyConnected(true);
  auto regmax = itk::RegionalMaximaImageFilter<FloatImage, MaskImage>::New();
  regmax->SetInput(hmax->GetOutput());
  regmax->SetFullyConnected(true);
  regmax->SetFlatIsMaxima(false);
  regmax->SetForegroundValue(1);
  regmax->SetBackgroundValue(0);
  auto marker_in_fg = itk::MaskImageFilter<MaskImage, MaskImage, MaskImage>::New();
  marker_in_fg->SetInput(regmax->GetOutput());
  marker_in_fg->SetMaskImage(binary);
  auto cc = itk::ConnectedComponentImageFilter<MaskImage, LabelImage>::New();
  cc->SetInput(marker_in_fg->GetOutput());
  cc->SetFullyConnected(true);
  cc->Update();
  LabelImage::Pointer markers = cc->GetOutput();
  markers->DisconnectPipeline();
  std::fprintf(stderr, "itk_segment: %lu markers\n", static_cast<unsigned long>(cc->GetObjectCount()));
  timer.done("markers");

  // 8. watershed from markers on -distance, every voxel labelled (no dam lines),
  //    then masked to the foreground
  FloatImage::Pointer relief = FloatImage::New();
  relief->CopyInformation(dist);
  relief->SetRegions(dist->GetLargestPossibleRegion());
  relief->Allocate();
  {
    itk::ImageRegionConstIterator<FloatImage> in(dist, dist->GetLargestPossibleRegion());
    itk::ImageRegionIterator<FloatImage> out(relief, relief->GetLargestPossibleRegion());
    for (; !in.IsAtEnd(); ++in, ++out) out.Set(-in.Get());
  }
  dist = nullptr;
  auto ws = itk::MorphologicalWatershedFromMarkersImageFilter<FloatImage, LabelImage>::New();
  ws->SetInput(relief);
  ws->SetMarkerImage(markers);
  ws->SetMarkWatershedLine(false);
  ws->SetFullyConnected(true);
  auto ws_fg = itk::MaskImageFilter<LabelImage, MaskImage, LabelImage>::New();
  ws_fg->SetInput(ws->GetOutput());
  ws_fg->SetMaskImage(binary);
  ws_fg->Update();
  LabelImage::Pointer labels = ws_fg->GetOutput();
  labels->DisconnectPipeline();
  relief = nullptr;
  markers = nullptr;
  timer.done("watershed");

  // 9. regions to spheres: centroid and volume-equivalent radius
  auto shapes = itk::LabelImageToShapeLabelMapFilter<LabelImage>::New();
  shapes->SetInput(labels);
  shapes->SetBackgroundValue(0);
  shapes->SetComputePerimeter(false);
  shapes->SetComputeFeretDiameter(false);
  shapes->SetComputeOrientedBoundingBox(false);
  shapes->Update();
  const auto* map = shapes->GetOutput();
  const double r = o.bead_radius_um;
  const double vmin = 4.0 / 3.0 * M_PI * std::pow(0.4 * r, 3), vmax = 4.0 / 3.0 * M_PI * std::pow(2.0 * r, 3);
  struct Bead {
    double x, y, z, r;
  };
  std::vector<Bead> beads;
  for (std::size_t i = 0; i < map->GetNumberOfLabelObjects(); ++i) {
    const auto* obj = map->GetNthLabelObject(i);
    const double v = obj->GetPhysicalSize();  // um^3
    if (v < vmin || v > vmax) continue;        // wall pieces, noise specks
    const auto c = obj->GetCentroid();         // physical, voxel centres at (i+0.5) s
    beads.push_back({c[0], c[1], c[2], std::cbrt(3.0 * v / (4.0 * M_PI))});
  }
  timer.done("spheres");

  // 10. contract CSV, written to a temporary name and renamed
  const std::string partial = o.out + ".partial";
  {
    std::ofstream f(partial);
    if (!f) throw std::runtime_error("cannot write " + partial);
    f << "id,x_um,y_um,z_um,r_um,status\n";
    char line[160];
    for (std::size_t i = 0; i < beads.size(); ++i) {
      std::snprintf(line, sizeof line, "%zu,%.3f,%.3f,%.3f,%.3f,auto\n", i + 1, beads[i].x, beads[i].y, beads[i].z,
                    beads[i].r);
      f << line;
    }
    f.close();
    if (!f) throw std::runtime_error("write failed: " + partial);
  }
  if (std::rename(partial.c_str(), o.out.c_str()) != 0) throw std::runtime_error("cannot rename to " + o.out);
  timer.done("write");
  std::fprintf(stderr, "itk_segment: %zu beads (voxel %.3g um), total %.3f s\n", beads.size(), s, timer.total());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_args(argc, argv));
  } catch (const BadArgument& e) {
    std::fprintf(stderr, "itk_segment: %s\n", e.what());
    return 2;
  } catch (const itk::ExceptionObject& e) {
    std::fprintf(stderr, "itk_segment: ITK error: %s\n", e.GetDescription());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "itk_segment: %s\n", e.what());
    return 1;
  }
}
