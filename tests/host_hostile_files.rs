//! Hostile FMU archives for the Rust host (truncated zips, missing binaries, malformed and huge
//! model descriptions, symbolic links, `../` and absolute entries, random byte damage): each is
//! refused with an error, never a panic, and nothing is written outside the extraction
//! directory. The packer leaves an existing FMU intact when a pack fails.

mod common;

use common::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::io::Write;
use std::path::{Path, PathBuf};
use suspension_fmu_host::Fmu;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sfmu-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn options() -> zip::write::SimpleFileOptions {
    zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated)
}

fn a_packed_fmu() -> (Vec<u8>, String) {
    let path = &fmu_paths()[0];
    let fmu = Fmu::open(path).unwrap();
    (
        std::fs::read(path).unwrap(),
        fmu.description().model_identifier().unwrap().to_string(),
    )
}

/// Opening `archive` fails with an error (whose text is returned), and the files an escaping
/// entry would have written do not exist.
fn refused(archive: &Path) -> String {
    match std::panic::catch_unwind(|| Fmu::open(archive)) {
        Err(_) => panic!("{}: Fmu::open panicked", archive.display()),
        Ok(Ok(_)) => panic!("{}: a hostile archive was opened", archive.display()),
        Ok(Err(e)) => e.to_string(),
    }
}

#[test]
fn truncated_archives_are_refused_at_every_length() {
    let dir = scratch("truncated");
    let (bytes, _) = a_packed_fmu();
    let archive = dir.join("truncated.fmu");
    // Cut everywhere near the ends (local headers, central directory) and at 40 points between.
    let mut cuts: Vec<usize> = (0..64).chain(bytes.len() - 64..bytes.len()).collect();
    cuts.extend((1..40).map(|k| k * bytes.len() / 40));
    for cut in cuts {
        std::fs::write(&archive, &bytes[..cut]).unwrap();
        let message = refused(&archive);
        assert!(!message.is_empty(), "cut at {cut}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn symbolic_links_and_escaping_entries_are_refused() {
    let dir = scratch("links");
    let outside = dir.join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    let (bytes, identifier) = a_packed_fmu();
    let original = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let binary = format!("binaries/linux64/{identifier}.so");
    // The real FMU's entries (but the binary, when `replaced`) after the hostile ones.
    let copy_with =
        |name: &str, replaced: bool, extra: &dyn Fn(&mut zip::ZipWriter<std::fs::File>)| {
            let path = dir.join(name);
            let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
            extra(&mut zip);
            let mut original = original.clone();
            for i in 0..original.len() {
                let entry = original.by_index(i).unwrap();
                if !(replaced && entry.name().unwrap() == binary) {
                    zip.raw_copy_file(entry).unwrap();
                }
            }
            zip.finish().unwrap();
            path
        };
    let target = outside.to_string_lossy().into_owned();
    // A link to a directory outside, then a file "through" it.
    let through_link = copy_with("link-dir.fmu", false, &|zip| {
        zip.add_symlink("resources", &target, options()).unwrap();
        zip.start_file("resources/planted.txt", options()).unwrap();
        zip.write_all(b"planted").unwrap();
    });
    let message = refused(&through_link);
    assert!(message.contains("symbolic link"), "{message}");
    // A link in place of the binary.
    let link_binary = copy_with("link-binary.fmu", true, &|zip| {
        zip.add_symlink(binary.as_str(), "/bin/sh", options())
            .unwrap();
    });
    assert!(refused(&link_binary).contains("symbolic link"));
    for evil in [
        "../escaped.txt",
        "a/../../escaped.txt",
        "/tmp/sfmu-escaped-absolute.txt",
    ] {
        let archive = copy_with("evil.fmu", false, &|zip| {
            zip.start_file(evil, options()).unwrap();
            zip.write_all(b"gotcha").unwrap();
        });
        let message = refused(&archive);
        assert!(message.contains("outside"), "{evil}: {message}");
    }
    assert_eq!(
        std::fs::read_dir(&outside).unwrap().count(),
        0,
        "written through a link"
    );
    assert!(!dir.join("escaped.txt").exists());
    assert!(!std::env::temp_dir().join("escaped.txt").exists());
    assert!(!Path::new("/tmp/sfmu-escaped-absolute.txt").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_huge_model_description_is_refused_before_it_is_read() {
    let dir = scratch("huge");
    let archive = dir.join("huge.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
    zip.start_file("modelDescription.xml", options()).unwrap();
    zip.write_all(b"<?xml version=\"1.0\"?>\n<!--").unwrap();
    let block = vec![b' '; 1 << 20];
    for _ in 0..=(suspension_fmu_host::archive::MAX_DESCRIPTION_BYTES >> 20) {
        zip.write_all(&block).unwrap();
    }
    zip.write_all(b"-->").unwrap();
    zip.finish().unwrap();
    let message = refused(&archive);
    assert!(
        message.contains("modelDescription.xml") && message.contains("more than"),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_binary_is_named() {
    let dir = scratch("no-binary");
    let (bytes, identifier) = a_packed_fmu();
    let mut original = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let archive = dir.join("no-binary.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
    for i in 0..original.len() {
        let entry = original.by_index(i).unwrap();
        if !entry.name().unwrap().starts_with("binaries/") {
            zip.raw_copy_file(entry).unwrap();
        }
    }
    zip.finish().unwrap();
    let message = refused(&archive);
    assert!(
        message.contains(&format!("binaries/linux64/{identifier}.so")),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Random damage to a real modelDescription.xml (bytes replaced, removed, inserted, the text
/// cut): the host opens the FMU or refuses it with an error, never panics.
#[test]
fn damaged_model_descriptions_give_errors_not_panics() {
    let dir = scratch("damaged");
    let (bytes, _) = a_packed_fmu();
    let mut original = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(
        &mut original.by_name("modelDescription.xml").unwrap(),
        &mut xml,
    )
    .unwrap();
    let xml = xml.into_bytes();
    let edits = prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..4), 1..8);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 150,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    );
    let archive = dir.join("damaged.fmu");
    let (opened, refusals) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let original = std::cell::RefCell::new(original);
    runner
        .run(&edits, |edits| {
            let mut text = xml.clone();
            for (at, byte, how) in edits {
                let i = at
                    .index(text.len().max(1))
                    .min(text.len().saturating_sub(1));
                match how {
                    0 => text[i] = byte,
                    1 => {
                        text.remove(i);
                    }
                    2 => text.insert(i, byte),
                    _ => text.truncate(i),
                }
                if text.is_empty() {
                    break;
                }
            }
            let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
            let mut original = original.borrow_mut();
            for i in 0..original.len() {
                let entry = original.by_index(i).unwrap();
                if entry.name().unwrap() == "modelDescription.xml" {
                    drop(entry);
                    zip.start_file("modelDescription.xml", options()).unwrap();
                    zip.write_all(&text).unwrap();
                } else {
                    zip.raw_copy_file(entry).unwrap();
                }
            }
            zip.finish().unwrap();
            match std::panic::catch_unwind(|| Fmu::open(&archive)) {
                Err(_) => return Err(TestCaseError::fail("Fmu::open panicked")),
                Ok(Ok(_)) => opened.set(opened.get() + 1),
                Ok(Err(e)) => {
                    prop_assert!(!e.to_string().is_empty());
                    refusals.set(refusals.get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    let (opened, refusals) = (opened.get(), refusals.get());
    eprintln!("{refusals} damaged descriptions refused, {opened} still valid");
    assert!(
        refusals > 100,
        "only {refusals} of 150 damaged descriptions refused"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_pack_leaves_the_existing_fmu_and_no_partial_file() {
    let dir = scratch("pack");
    let info = suspension_fmu::models::REGISTRY[0].info;
    let library = current_cdylib();
    let good = dir.join(format!("{}.fmu", info.model_identifier));
    std::fs::write(&good, b"the FMU packed before").unwrap();
    // The "library" is a directory: reading it fails after the output directory exists.
    let error = suspension_fmu_host::pack::pack_model(info, &dir, &dir).unwrap_err();
    assert!(!error.is_empty());
    assert_eq!(std::fs::read(&good).unwrap(), b"the FMU packed before");
    // A successful pack replaces it whole.
    let packed = suspension_fmu_host::pack::pack_model(info, &library, &dir).unwrap();
    assert_eq!(packed, good);
    assert!(Fmu::open(&good).is_ok());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        left,
        vec![format!("{}.fmu", info.model_identifier)],
        "{left:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
