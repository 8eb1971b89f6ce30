// The classifier's model file (classifier_model_file.h): format 3 round trips, format 2 (OpenCV's
// SVM objects) and format 3 without the later flags still load, and broken files are refused by
// file and field.
#include "perception/classification/classifier_model_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A model of the paper's features (1764 HOG values per row) with random weights.
ClassifierModel RandomModel(const ClassifierFeatures& features, std::uint64_t seed) {
  Random random(seed);
  ClassifierModel model;
  model.features = features;
  model.class_ids = {0, 3, 7};
  model.class_names = {"background", "can", "teapot"};
  for (size_t c = 0; c < model.class_ids.size(); ++c) {
    LinearSvm svm;
    for (int k = 0; k < FeatureRowSize(features); ++k) {
      svm.weights.push_back(static_cast<float>(random.Normal()));
    }
    svm.rho = random.Uniform(-1.0, 1.0);
    model.svms.push_back(svm);
  }
  return model;
}

void ExpectSameModel(const ClassifierModel& a, const ClassifierModel& b) {
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.class_ids, b.class_ids);
  EXPECT_EQ(a.class_names, b.class_names);
  ASSERT_EQ(a.svms.size(), b.svms.size());
  for (size_t c = 0; c < a.svms.size(); ++c) {
    EXPECT_EQ(a.svms[c].weights, b.svms[c].weights) << c;  // floats are written exactly
    EXPECT_DOUBLE_EQ(a.svms[c].rho, b.svms[c].rho) << c;
  }
}

// Refused with an InputError naming `path`, and `field` with a message holding `text` unless
// `field` is null (whatever field a broken file trips first).
void ExpectRefused(const std::string& path, const char* field, const std::string& text) {
  try {
    ReadClassifierModelFile(path);
    FAIL() << path;
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path) << error.what();
    if (field == nullptr) return;
    EXPECT_EQ(error.field(), field) << error.what();
    EXPECT_NE(std::string(error.what()).find(text), std::string::npos) << error.what();
  }
}

TEST(ClassifierModelFileTest, RoundTripsEveryFeatureSet) {
  testing::TempDir dir;
  ClassifierFeatures some = ClassifierFeatures::Paper();
  some.size = some.extents = true;
  some.size_weight = 2.0;
  for (const ClassifierFeatures& features :
       {ClassifierFeatures{}, ClassifierFeatures::Paper(), some}) {
    const ClassifierModel model = RandomModel(features, 1);
    WriteClassifierModelFile(model, dir.File("model.yml"));
    ExpectSameModel(model, ReadClassifierModelFile(dir.File("model.yml")));
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("model.yml.tmp.yml")));  // no temporary left
  const std::string text = ReadText(dir.File("model.yml"));
  EXPECT_NE(text.find("format: meshgrasp-hog-svm-3"), std::string::npos);
  EXPECT_NE(text.find("use_extents: 1"), std::string::npos);
}

// Format 3 files written before the extents and the height existed lack use_extents and
// use_height: they load, without those features.
TEST(ClassifierModelFileTest, FileWithoutTheLaterFlagsLoads) {
  testing::TempDir dir;
  ClassifierFeatures features;
  features.extents = features.height = false;
  const ClassifierModel model = RandomModel(features, 2);
  WriteClassifierModelFile(model, dir.File("model.yml"));
  std::string text = ReadText(dir.File("model.yml"));
  for (const std::string field : {"use_extents: 0\n", "use_height: 0\n"}) {
    const size_t at = text.find(field);
    ASSERT_NE(at, std::string::npos) << field;
    text.erase(at, field.size());
  }
  ExpectSameModel(model, ReadClassifierModelFile(dir.Write("older.yml", text)));
  // use_size has always been there: without it the file is refused.
  const size_t at = text.find("use_size: 1\n");
  ASSERT_NE(at, std::string::npos);
  ExpectRefused(dir.Write("no_size.yml", text.substr(0, at) + text.substr(at + 12)), "use_size",
                "missing");
}

// Format 2 held OpenCV's SVM objects: they are read and converted to weight vectors whose scores
// are OpenCV's own decision values (its RAW_OUTPUT), oriented so that the class scores positive.
TEST(ClassifierModelFileTest, OpenCvSvmFileOfFormat2IsConverted) {
  testing::TempDir dir;
  const int columns = FeatureRowSize(ClassifierFeatures::Paper());
  Random random(3);
  cv::Mat samples(60, columns, CV_32F), labels(60, 1, CV_32S);
  for (int i = 0; i < samples.rows; ++i) {
    const bool positive = i % 3 == 0;
    for (int k = 0; k < columns; ++k) {
      samples.at<float>(i, k) =
          static_cast<float>(random.Normal() + (positive && k < 40 ? 1.5 : 0.0));
    }
    labels.at<int>(i) = positive ? 1 : -1;
  }
  std::vector<cv::Ptr<cv::ml::SVM>> svms;
  const std::string path = dir.File("format2.yml");
  {
    cv::FileStorage storage(path, cv::FileStorage::WRITE);
    storage << "format"
            << "meshgrasp-hog-svm-2"
            << "crop_size" << 64 << "use_depth" << 0 << "use_size" << 0 << "use_context" << 0
            << "context_margin" << kContextMargin << "size_weight" << 4.0 << "class_ids"
            << std::vector<int>{0, 1} << "class_names"
            << std::vector<std::string>{"background", "disc"};
    for (int c = 0; c < 2; ++c) {
      cv::Mat class_labels = c == 0 ? -labels : labels;
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->setKernel(cv::ml::SVM::LINEAR);
      svm->setC(0.1);
      svm->train(samples, cv::ml::ROW_SAMPLE, class_labels);
      storage << ("svm_" + std::to_string(c)) << "{";
      svm->write(storage);
      storage << "}";
      svms.push_back(svm);
    }
  }
  const ClassifierModel model = ReadClassifierModelFile(path);
  EXPECT_EQ(model.features, ClassifierFeatures::Paper());
  ASSERT_EQ(model.svms.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 10; ++i) {
      const std::vector<float> x(samples.ptr<float>(i), samples.ptr<float>(i) + columns);
      cv::Mat raw, label;
      svms[c]->predict(samples.row(i), raw, cv::ml::StatModel::RAW_OUTPUT);
      svms[c]->predict(samples.row(i), label);
      const double score = model.svms[c].Score(x);
      // The magnitude is OpenCV's; the sign says the predicted label (+1: this class).
      EXPECT_NEAR(std::abs(score), std::abs(raw.at<float>(0)), 1e-3 * (1.0 + std::abs(score)));
      EXPECT_EQ(score > 0.0, label.at<float>(0) > 0.0f) << c << " " << i;
    }
  }
  // Written again, it is format 3 with the same scores.
  WriteClassifierModelFile(model, dir.File("format3.yml"));
  ExpectSameModel(model, ReadClassifierModelFile(dir.File("format3.yml")));
}

TEST(ClassifierModelFileTest, BrokenFilesAreRefusedByFileAndField) {
  testing::TempDir dir;
  const ClassifierModel model = RandomModel(ClassifierFeatures::Paper(), 4);
  WriteClassifierModelFile(model, dir.File("model.yml"));
  const std::string text = ReadText(dir.File("model.yml"));
  const auto edited = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string copy = text;
    const size_t at = copy.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) copy.replace(at, from.size(), to);
    return dir.Write(name, copy);
  };
  ExpectRefused(dir.File("missing.yml"), "", "does not exist");
  ExpectRefused(dir.Write("foreign.yml", "%YAML:1.0\n---\nformat: something-else\n"), "format",
                "not a meshgrasp HOG+SVM model");
  ExpectRefused(edited("v1.yml", "meshgrasp-hog-svm-3", "meshgrasp-hog-svm-1"), "format",
                "another version");
  ExpectRefused(edited("crop.yml", "crop_size: 64", "crop_size: 32"), "crop_size", "64");
  ExpectRefused(edited("flag.yml", "use_depth: 0", "use_depth: maybe"), "use_depth",
                "not an integer");
  ExpectRefused(edited("height.yml", "use_height: 0", "use_height: \"no\""), "use_height",
                "not an integer");
  ExpectRefused(edited("margin.yml", "context_margin: 5.0000000000000000e-01",
                       "context_margin: 2.5000000000000000e-01"),
                "context_margin", "not this build's");
  ExpectRefused(edited("weight.yml", "size_weight: 4.", "size_weight: -4."), "size_weight",
                "positive");
  ExpectRefused(edited("classes.yml", "   - background\n", ""), "class_ids", "class_names");
  ExpectRefused(edited("short.yml", "cols: 1764", "cols: 1"), "svm_0.weights", "unreadable");
  ExpectRefused(edited("doubles.yml", "dt: f", "dt: d"), "svm_0.weights", "1764 finite floats");
  ExpectRefused(edited("rho.yml", "rho: ", "rhi: "), "svm_0.rho", "missing");
  ExpectRefused(dir.Write("truncated.yml", text.substr(0, text.size() / 2)), nullptr, "");
  ExpectRefused(dir.Write("binary.yml", std::string("\x00\x01\x02 not yaml", 12)), nullptr, "");
  // fuzz_classifier_file's find: OpenCV's YAML parser never returned on it (NUL bytes in a
  // sequence); it is refused before OpenCV reads it.
  const unsigned char looping[] = {
      0x25, 0x59, 0x41, 0x4d, 0x4c, 0x3a, 0x31, 0x2e, 0x30, 0x0a, 0x2d, 0x2d, 0x2d, 0xff, 0xff,
      0x6f, 0x72, 0x6d, 0x61, 0x74, 0x3a, 0x2d, 0x20, 0x62, 0x61, 0x63, 0x6b, 0x67, 0x72, 0x6f,
      0x75, 0x6e, 0x64, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86,
      0x86, 0x86, 0x86, 0x86, 0x86, 0x20, 0x20, 0x2e, 0x39, 0x20, 0x20, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86, 0x86,
      0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x36, 0x65, 0x2c, 0x30, 0x20, 0x33, 0x2c, 0x2d, 0x32,
      0x0a, 0x20, 0x20, 0x2e, 0x39, 0x20, 0x20, 0x25, 0x59, 0x41, 0x4d, 0x4c, 0x3a, 0x31, 0x2e,
      0x6b, 0x4d, 0x4c, 0x3a, 0x31, 0x2e, 0x6b, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x2d, 0x32,
      0x2e, 0x39};
  ExpectRefused(dir.Write("looping.yml", std::string(std::begin(looping), std::end(looping))), "",
                "control character");
}

TEST(ClassifierModelFileTest, UnwritableFolderLeavesNoFile) {
  testing::TempDir dir;
  const std::string path = dir.File("no/such/folder/model.yml");
  EXPECT_THROW(WriteClassifierModelFile(RandomModel(ClassifierFeatures::Paper(), 5), path),
               InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.File("no")));
}

}  // namespace
}  // namespace meshgrasp
