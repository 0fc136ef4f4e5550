#pragma once
// Where an image or a cloud handed to a component came from. Components that
// compute from pixels or points ignore it; components that read features
// computed elsewhere (features from files, external commands) use it to find
// the file of this very input.
#include <string>

namespace fb {

struct InputSource {
  // The file the input was read from; empty when featbench generated it
  // (a transformed view, a synthetic image).
  std::string path;
  // The dataset item it belongs to ("graf1", "shapes-0", "bunny").
  std::string sequence;
  // The input within its item: the file's stem for a read input, the item id
  // for a generated item, "<transform>@<level>" for a transformed view (the
  // name `featbench export-images` gives its file).
  std::string name;
  bool generated() const { return path.empty(); }
  // "graf1/graf3 (/path/graf3.png)" or "shapes-0/rotation@30 (generated)", for messages.
  std::string describe() const {
    return sequence + "/" + name + (path.empty() ? std::string(" (generated)") : " (" + path + ")");
  }
};

}  // namespace fb
