#pragma once
// What the `command` components share (detectors/command.cpp: detector2d and
// detector3d; descriptors/command.cpp: descriptor2d and descriptor3d): their
// common parameters, the names of the files in a call's folder, the
// placeholder values every call has, and the one-line errors about the
// command's output. README: "External commands".
#include <opencv2/core.hpp>

#include <map>
#include <stdexcept>
#include <string>

#include "detectors/feature_io.hpp"
#include "harness/core/command.hpp"
#include "harness/core/options.hpp"
#include "harness/core/source.hpp"

namespace fb {

// "command" (its doc names the kind's placeholders), "timeout_s" and
// "startup_command", bound to ExternalCommand::Spec.
ParamBinding<ExternalCommand::Spec> command_spec_params(const std::string& command_doc);

// The 2D output formats a command may write (FeatureFormat by name).
const EnumTable<FeatureFormat>& command_formats_2d();
// The 3D ones: text, npy, npz.
const EnumTable<FeatureFormat>& command_formats_3d();
// "out.npz": `ext`, or the format's usual extension (npz, npy, yml, aff, txt).
std::string command_file_name(const std::string& stem, const std::string& ext, FeatureFormat f);
// Throws InputError(where) unless `ext` is empty or letters, digits, '.', '_', '-' (no leading dot).
void check_command_ext(const std::string& ext, const std::string& where);
// where + "." + name, or name alone when where is empty (a component built outside a suite).
std::string param_field(const std::string& where, const std::string& name);

// {dir}, {name}, {sequence}.
std::map<std::string, std::string> command_values(const std::string& dir, const InputSource& src);
// The same for the provenance's example command line (the folder as
// $TMPDIR/featbench-cmd-XXXXXX).
std::map<std::string, std::string> command_example_values(const std::string& item);
// The image as an 8-bit PNG (fast compression). Throws std::runtime_error.
void write_command_image(const std::string& path, const cv::Mat& gray8);
// Throws std::runtime_error (one line, with the stderr's tail) unless the
// command wrote `out`.
void require_command_output(const ExternalCommand& cmd, const std::string& out, const std::string& dir);
// "command 'python3' 'det.py' wrote a bad output file: <the reader's message>".
std::runtime_error bad_command_output(const ExternalCommand& cmd, const std::exception& e);
// %.9g.
std::string number_text(double v);

}  // namespace fb
