#include "nodes/film_space.h"

#include <sstream>

namespace filmcomp::nodes {

std::vector<std::string> filmWeightedChannels(const ImageInfo& info) {
    std::vector<std::string> out;
    auto it = info.metadata.find(kFilmChannelsKey);
    if (it == info.metadata.end()) return out;
    std::istringstream in(it->second);
    std::string name;
    while (std::getline(in, name, ','))
        if (info.hasChannel(name)) out.push_back(name);
    return out;
}

}  // namespace filmcomp::nodes
