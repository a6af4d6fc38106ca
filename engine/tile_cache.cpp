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

void TileCache::added(CacheEntry& entry, size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    entry.chargedBytes = bytes;
    heldBytes_ += bytes;
    evictOverBudget();
}

void TileCache::evictOverBudget() {
    while (heldBytes_ > budget_ && !lru_.empty()) {
        auto it = entries_.find(lru_.front());
        heldBytes_ -= it->second->chargedBytes;
        entries_.erase(it);
        lru_.pop_front();
    }
}

TileCache::Accounts TileCache::endRender() {
    std::lock_guard<std::mutex> lock(mutex_);
    Accounts accounts;
    for (auto it = entries_.begin(); it != entries_.end();) {
        CacheEntry& e = *it->second;
        accounts.unreleased += e.pendingUses.exchange(0);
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
    accounts.heldBytes = heldBytes_;
    return accounts;
}

}  // namespace filmcomp::engine
