#include "engine/tile_cache.h"

namespace filmcomp::engine {

std::shared_ptr<CacheEntry> TileCache::entry(const TileKey& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = entries_[key];
    if (!slot) slot = std::make_shared<CacheEntry>();
    if (slot->inLru) {
        // Wanted again: pinned until released, so it leaves the eviction order.
        lru_.erase(slot->lruPosition);
        slot->inLru = false;
    }
    return slot;
}

std::shared_ptr<CacheEntry> TileCache::findComputed(const TileKey& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(key);
    return it != entries_.end() && it->second->tile ? it->second : nullptr;
}

void TileCache::release(const TileKey& key, const std::shared_ptr<CacheEntry>& entry) {
    if (entry->pendingUses.fetch_sub(1) > 1) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (entry->inLru || entry->pendingUses.load() > 0) return;
    auto it = entries_.find(key);
    if (it == entries_.end() || it->second != entry) return;
    entry->lruPosition = lru_.insert(lru_.end(), key);
    entry->inLru = true;
    evictOverBudget();
}

void TileCache::added(size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    heldBytes_ += bytes;
    evictOverBudget();
}

void TileCache::evictOverBudget() {
    while (heldBytes_ > budget_ && !lru_.empty()) {
        auto it = entries_.find(lru_.front());
        heldBytes_ -= std::min(heldBytes_, it->second->tile ? it->second->tile->bytes() : 0);
        entries_.erase(it);
        lru_.pop_front();
    }
}

void TileCache::endRender() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end();) {
        CacheEntry& e = *it->second;
        e.pendingUses = 0;
        if (!e.tile) {
            if (e.inLru) lru_.erase(e.lruPosition);
            it = entries_.erase(it);
            continue;
        }
        if (!e.inLru) {
            e.lruPosition = lru_.insert(lru_.end(), it->first);
            e.inLru = true;
        }
        ++it;
    }
    evictOverBudget();
}

}  // namespace filmcomp::engine
