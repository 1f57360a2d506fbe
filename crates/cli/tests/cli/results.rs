//! `hmappo results`: the committed results page and the README's headline table are what the
//! command makes of the committed documents, and a changed document is caught.

use crate::util::hmappo_at_root;

#[test]
fn the_committed_results_pages_are_what_the_documents_give() {
    let out = hmappo_at_root(&["results", "--check"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_changed_document_makes_the_check_fail_and_a_rewrite_follows_it() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    std::fs::create_dir(&results).unwrap();
    for entry in std::fs::read_dir(format!("{root}/docs/results")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, results.join(p.file_name().unwrap())).unwrap();
    }
    let (page, readme) = (dir.path().join("RESULTS.md"), dir.path().join("README.md"));
    std::fs::copy(format!("{root}/docs/RESULTS.md"), &page).unwrap();
    std::fs::copy(format!("{root}/README.md"), &readme).unwrap();
    let args = |check: bool| {
        let mut a = vec![
            "results".to_string(),
            "--results".into(),
            results.display().to_string(),
            "--page".into(),
            page.display().to_string(),
            "--readme".into(),
            readme.display().to_string(),
        ];
        if check {
            a.push("--check".into());
        }
        a
    };
    let run = |check: bool| {
        let a = args(check);
        hmappo_at_root(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert!(run(true).status.success(), "the copies start equal");
    // H-MAPPO's first seed at an η 1e-3 higher: the headline's mean and the per-seed table
    // change.
    let doc = results.join("paper-seeds-eval.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&doc).unwrap()).unwrap();
    let eta = &mut json["methods"]["hmappo_1"]["efficiency"]["mean"];
    let raised = eta
        .as_f64()
        .expect("the document holds H-MAPPO's first seed")
        + 1e-3;
    *eta = serde_json::json!(raised);
    std::fs::write(&doc, serde_json::to_string(&json).unwrap()).unwrap();
    let out = run(true);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("RESULTS.md") && stderr.contains("README.md"),
        "{stderr}"
    );
    assert!(run(false).status.success());
    let shown = format!("{raised:.3e}");
    assert!(
        std::fs::read_to_string(&page).unwrap().contains(&shown),
        "{shown}"
    );
    assert!(run(true).status.success(), "a rewrite makes the check pass");
}
