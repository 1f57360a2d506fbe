//! Checkpoints verified before use: a changed byte in any file is refused with the file named,
//! the previous checkpoint (`DIR.old`) is taken when the newest is corrupt, and a checkpoint
//! written without checksums still loads, with a warning.

use std::path::Path;

use hrl::checkpoint;
use hrl::config::Algo;
use hrl::learner::{Learner, new_learner, resume_learner};

use crate::tiny::{bits, run, tiny};

/// Flips every bit of the byte in the middle of `path`.
fn flip_middle_byte(path: &Path) {
    let mut bytes = std::fs::read(path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(path, bytes).unwrap();
}

/// A learner of `algo` after one round, with its checkpoint saved in `dir`.
fn saved_after_one_round(algo: Algo, dir: &Path) -> Box<dyn Learner> {
    let (s, c) = tiny(algo);
    let mut t = new_learner(&s, &c).unwrap();
    t.train_round().unwrap();
    t.save_checkpoint(dir).unwrap();
    t
}

/// Copies every file of the folder `from` into a fresh folder `to`.
fn copy_folder(from: &Path, to: &Path) {
    if to.exists() {
        std::fs::remove_dir_all(to).unwrap();
    }
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

/// Every file of a checkpoint of `algo` but `meta.json`, each with its middle byte flipped in
/// a copy of the checkpoint, is refused both for training and for evaluation, and the error
/// names the file and its checksum. Returns the file names, for the caller to check that each
/// kind of file was among them.
fn every_flipped_file_is_refused(algo: Algo) -> Vec<String> {
    let (s, c) = tiny(algo);
    let dir = tempfile::tempdir().unwrap();
    let pristine = dir.path().join("pristine");
    saved_after_one_round(algo, &pristine);
    let mut files: Vec<String> = std::fs::read_dir(&pristine)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "meta.json")
        .collect();
    files.sort();
    let ckpt = dir.path().join("checkpoint");
    for file in &files {
        copy_folder(&pristine, &ckpt);
        flip_middle_byte(&ckpt.join(file));
        let err = resume_learner(&ckpt, &s, &c).err().expect("must refuse");
        let msg = err.to_string();
        assert!(
            msg.contains(file.as_str()) && msg.contains("checksum"),
            "{file}: {msg}"
        );
        let err = checkpoint::load_agent(&ckpt, &s, &c)
            .err()
            .expect("refused");
        assert!(err.to_string().contains(file.as_str()), "{file}: {err}");
    }
    copy_folder(&pristine, &ckpt);
    assert!(
        resume_learner(&ckpt, &s, &c).is_ok(),
        "the pristine copy loads"
    );
    files
}

#[test]
fn a_flipped_byte_in_any_file_of_an_hmappo_checkpoint_is_refused_by_name() {
    let files = every_flipped_file_is_refused(Algo::Hmappo);
    for kind in ["low_actor.bpk", "low_actor.adam.bpk", "value_norms.json"] {
        assert!(files.iter().any(|f| f == kind), "{kind} not in {files:?}");
    }
}

#[test]
fn a_flipped_byte_in_any_file_of_a_maddpg_checkpoint_is_refused_by_name() {
    let files = every_flipped_file_is_refused(Algo::Maddpg);
    for kind in [
        "slice_actor_0.bpk",
        "slice_critic_1.adam.bpk",
        "slot_target_critic_0.bpk",
        "slot_replay.bin",
        "slice_replay.bin",
    ] {
        assert!(files.iter().any(|f| f == kind), "{kind} not in {files:?}");
    }
}

#[test]
fn a_changed_value_in_meta_json_is_refused() {
    let (s, c) = tiny(Algo::Hmappo);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    saved_after_one_round(Algo::Hmappo, &ckpt);
    let p = ckpt.join("meta.json");
    let text = std::fs::read_to_string(&p).unwrap();
    let changed = text.replace("\"episodes_done\": 2", "\"episodes_done\": 3");
    assert_ne!(text, changed);
    std::fs::write(&p, changed).unwrap();
    let err = resume_learner(&ckpt, &s, &c).err().expect("must refuse");
    assert!(err.to_string().contains("meta.json"), "{err}");
}

/// A corrupt newest checkpoint with a good `DIR.old`: the load says so and takes `DIR.old`, and
/// training from it ends bit for bit where an uninterrupted run ends.
fn a_corrupt_newest_falls_back_to_old(algo: Algo, file: &str) {
    let (s, c) = tiny(algo);
    let whole = run(algo, c.seed);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let mut t = new_learner(&s, &c).unwrap();
    let mut rows = t.train_round().unwrap();
    t.save_checkpoint(&ckpt).unwrap();
    t.train_round().unwrap();
    t.save_checkpoint(&ckpt).unwrap();
    drop(t);
    flip_middle_byte(&ckpt.join(file));
    let (mut t, opened) = resume_learner(&ckpt, &s, &c).unwrap();
    assert_eq!(opened.meta.episodes_done, 2, "{algo:?}");
    assert!(opened.dir.ends_with("checkpoint.old"), "{:?}", opened.dir);
    let said = opened.warnings.join("\n");
    assert!(
        said.contains(file) && said.contains("checkpoint.old"),
        "{said}"
    );
    while !t.finished() {
        rows.extend(t.train_round().unwrap());
    }
    assert_eq!(bits(&rows), bits(&whole), "{algo:?}");
}

#[test]
fn hmappo_resumes_from_old_when_the_newest_is_corrupt() {
    a_corrupt_newest_falls_back_to_old(Algo::Hmappo, "low_actor.bpk");
}

#[test]
fn maddpg_resumes_from_old_when_the_newest_is_corrupt() {
    a_corrupt_newest_falls_back_to_old(Algo::Maddpg, "slice_replay.bin");
}

#[test]
fn when_both_are_corrupt_the_error_names_the_newest_file() {
    let (s, c) = tiny(Algo::Hmappo);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let mut t = saved_after_one_round(Algo::Hmappo, &ckpt);
    t.train_round().unwrap();
    t.save_checkpoint(&ckpt).unwrap();
    flip_middle_byte(&ckpt.join("low_critic.bpk"));
    flip_middle_byte(&dir.path().join("checkpoint.old/high_actor.bpk"));
    let err = resume_learner(&ckpt, &s, &c).err().expect("must refuse");
    let msg = err.to_string();
    assert!(msg.contains("low_critic.bpk"), "{msg}");
}

#[test]
fn a_checkpoint_without_checksums_loads_with_a_warning() {
    let (s, c) = tiny(Algo::Hmappo);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    saved_after_one_round(Algo::Hmappo, &ckpt);
    let p = ckpt.join("meta.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let obj = meta.as_object_mut().unwrap();
    obj.remove("checksums").expect("checksums are recorded");
    obj.remove("meta_checksum")
        .expect("meta.json's own digest is recorded");
    std::fs::write(&p, serde_json::to_string_pretty(&meta).unwrap()).unwrap();
    let (_, opened) = resume_learner(&ckpt, &s, &c).unwrap();
    assert_eq!(opened.meta.episodes_done, 2);
    assert_eq!(opened.warnings.len(), 1, "{:?}", opened.warnings);
    assert!(opened.warnings[0].contains("no checksums"));
}
