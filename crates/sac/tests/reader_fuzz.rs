//! The checkpoint and settings readers under random input: random bytes, flipped bytes,
//! truncations, and headers rewritten with random sizes and a valid checksum (a hostile file).
//! None may panic, and no allocation may exceed a bound (a counting allocator watches every one).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
// A global allocator is an unsafe trait; this test binary's wrapper only forwards to `System`
// and records sizes. The library crates stay free of unsafe code.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use sac::{
    Agent, CHECKPOINT_FILE, POLICY_FILE, Pendulum, Policy, SacSettings, TrainSettings, Trainer,
};

/// The system allocator, recording the largest single request.
struct Counting;
static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to `System`, only recording the requested size.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's layout contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: as for `alloc`/`dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The largest allocation a reader may make for the fixtures below (a few tens of kB each):
/// its own 1 MB read buffers and the arrays the file holds, with room to spare.
const ALLOCATION_BOUND: usize = 16 << 20;

/// A small trainer checkpoint (with replay buffer) and its policy export.
fn fixtures(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let sac = SacSettings {
        hidden_sizes: vec![8],
        learning_starts: 50,
        batch_size: 8,
        normalize_observations: true,
        ..SacSettings::default()
    };
    let train = TrainSettings {
        total_steps: 200,
        eval_every_steps: 0,
        checkpoint_every_steps: 0,
        ..TrainSettings::default()
    };
    let mut t = Trainer::new(&sac, &train, Pendulum::new(), 3, dir).unwrap();
    t.run(&mut ()).unwrap();
    drop(t);
    (
        std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap(),
        std::fs::read(dir.join(POLICY_FILE)).unwrap(),
    )
}

/// Rewrites a container's header with `edit` and recomputes the header length and checksum, so
/// that only the header's claims are wrong.
fn with_header(bytes: &[u8], edit: impl Fn(&str) -> String) -> Vec<u8> {
    let n = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let json = std::str::from_utf8(&bytes[20..20 + n]).unwrap();
    let new = edit(json);
    let mut out = bytes[..12].to_vec();
    out.extend((new.len() as u64).to_le_bytes());
    out.extend(new.as_bytes());
    out.extend(&bytes[20 + n..bytes.len() - 8]);
    let sum = sac::checkpoint::checksum(&out);
    out.extend(sum.to_le_bytes());
    out
}

/// Replaces the `k`-th unsigned integer in the header's JSON by `value`.
fn replace_number(json: &str, k: usize, value: u64) -> String {
    let b = json.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit()
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric()
                    || b[i - 1] == b'.'
                    || b[i - 1] == b'-'
                    || b[i - 1] == b'e'))
        {
            let start = i;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i >= b.len() || (b[i] != b'.' && b[i] != b'e' && b[i] != b'E') {
                spans.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    if spans.is_empty() {
        return json.to_owned();
    }
    let (s, e) = spans[k % spans.len()];
    format!("{}{value}{}", &json[..s], &json[e..])
}

/// Loads `bytes` as every reader would, in a fresh folder; returns whether any accepted it.
fn load_all(bytes: &[u8]) -> bool {
    let tmp = tempfile::tempdir().unwrap();
    let ckpt = tmp.path().join(CHECKPOINT_FILE);
    std::fs::write(&ckpt, bytes).unwrap();
    let before = LARGEST.swap(0, Ordering::Relaxed);
    let a = Trainer::resume(tmp.path(), Pendulum::new(), None).is_ok();
    let b = Agent::load(&ckpt).is_ok();
    let c = Policy::load(&ckpt).is_ok();
    let largest = LARGEST.swap(before, Ordering::Relaxed);
    assert!(
        largest <= ALLOCATION_BOUND,
        "a reader allocated {largest} bytes at once for a {} byte file",
        bytes.len()
    );
    a || b || c
}

fn small_values() -> impl Strategy<Value = u64> {
    prop_oneof![
        0u64..64,
        Just(u64::from(u32::MAX)),
        Just(1 << 40),
        Just(u64::MAX / 3),
        Just(u64::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_are_refused(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        prop_assert!(!load_all(&bytes));
        let mut with_magic = b"JSACCKPT\x01\x00\x00\x00".to_vec();
        with_magic.extend(&bytes);
        prop_assert!(!load_all(&with_magic));
    }

    #[test]
    fn flipped_and_truncated_checkpoints_are_refused(pos in any::<prop::sample::Index>(), bit in 0u8..8, cut in any::<prop::sample::Index>()) {
        let tmp = tempfile::tempdir().unwrap();
        let (ckpt, policy) = fixtures(tmp.path());
        for good in [&ckpt, &policy] {
            let mut flipped = good.clone();
            flipped[pos.index(good.len())] ^= 1 << bit;
            prop_assert!(!load_all(&flipped));
            prop_assert!(!load_all(&good[..cut.index(good.len())]));
        }
    }

    #[test]
    fn headers_with_random_sizes_and_a_valid_checksum_never_overallocate(k in 0usize..400, value in small_values()) {
        let tmp = tempfile::tempdir().unwrap();
        let (ckpt, policy) = fixtures(tmp.path());
        for good in [&ckpt, &policy] {
            let forged = with_header(good, |j| replace_number(j, k, value));
            // accepted only if the edit changed nothing that matters; never a panic or a huge
            // allocation
            let _ = load_all(&forged);
        }
    }

    #[test]
    fn random_settings_values_are_parsed_or_refused_never_a_panic(
        key in prop::sample::select(vec![
            "hidden_sizes", "buffer_size", "batch_size", "threads", "gradient_steps",
            "train_freq", "learning_rate", "gamma", "tau", "log_std_min", "obs_clip",
            "initial_log_std", "target_entropy",
        ]),
        value in prop_oneof![
            any::<i64>().prop_map(|v| v.to_string()),
            any::<f64>().prop_map(|v| format!("{v:?}")),
            Just("nan".to_owned()), Just("-inf".to_owned()),
            proptest::collection::vec(any::<i32>(), 0..12).prop_map(|v| format!("{v:?}")),
            "[a-z\"]{0,8}".prop_map(|s| format!("\"{s}\"")),
        ],
    ) {
        if let Ok(s) = SacSettings::from_toml_str(&format!("{key} = {value}")) {
            prop_assert!(s.threads <= sac::MAX_THREADS);
            prop_assert!(s.batch_size <= sac::MAX_BATCH_SIZE);
            prop_assert!(s.buffer_size <= sac::MAX_BUFFER_SIZE);
            prop_assert!(s.hidden_sizes.len() <= sac::MAX_HIDDEN_LAYERS);
            prop_assert!(s.hidden_sizes.iter().all(|w| *w <= sac::MAX_HIDDEN_WIDTH));
            prop_assert!(s.learning_rate.is_finite() && s.tau.is_finite());
        }
        for key in ["total_steps", "eval_episodes", "mean_return_window", "progress_every_steps"] {
            if let Ok(t) = TrainSettings::from_toml_str(&format!("{key} = {value}")) {
                prop_assert!(t.eval_episodes <= sac::MAX_EVAL_EPISODES);
                prop_assert!(t.mean_return_window <= sac::MAX_MEAN_RETURN_WINDOW);
            }
        }
    }
}

/// The unedited fixtures load: the fuzz cases above are refusals of broken files, not of all.
#[test]
fn the_fixtures_themselves_load() {
    let tmp = tempfile::tempdir().unwrap();
    let (ckpt, policy) = fixtures(tmp.path());
    assert!(load_all(&ckpt));
    let p = tmp.path().join("p.sacp");
    std::fs::write(&p, &policy).unwrap();
    assert!(Policy::load(&p).is_ok());
}
