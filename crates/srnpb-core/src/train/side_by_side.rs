//! Several networks of one kind trained side by side (the shape and the course networks), each
//! from its own config and seed, with their progress reported on the caller's thread.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use crate::config::Config;
use crate::error::Result;
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;
use crate::train::{Control, Progress, Stage, Trainer};

/// Trains one network per config on `data`, all at once. Between the parallel parts of its
/// batch epochs each runs serially, so together they keep the cores busier than one after
/// another (README); each depends on its config alone, so the results are those of training them
/// in turn. `observer` hears every `every` epochs of any of them, with the epochs summed over
/// all; [`Control::Stop`] or a failing network stops them all.
pub(crate) fn train_side_by_side(
    data: &[(String, Sequence)],
    configs: &[Config],
    stage: Stage,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Vec<Srnpb>> {
    let total: usize = configs.iter().map(|c| c.epochs).sum();
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<(usize, f64)>();
    let stop_ref = &stop;
    let results: Vec<Result<Srnpb>> = std::thread::scope(|s| {
        let handles: Vec<_> = configs
            .iter()
            .map(|config| {
                let tx = tx.clone();
                s.spawn(move || {
                    let trained = train_member(data, config, every, stop_ref, &tx);
                    if trained.is_err() {
                        stop_ref.store(true, Ordering::Relaxed);
                    }
                    trained
                })
            })
            .collect();
        drop(tx);
        let mut done = 0;
        for (epochs_since, loss) in rx {
            done += epochs_since;
            let progress = Progress {
                epoch: done,
                epochs: total,
                loss,
                stage,
            };
            if observer(&progress) == Control::Stop {
                stop.store(true, Ordering::Relaxed);
            }
        }
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    });
    results.into_iter().collect()
}

/// One network trained for its config's epochs or until `stop`, sending (epochs since the last
/// report, loss) every `every` epochs and at the last.
fn train_member(
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    stop: &AtomicBool,
    progress: &mpsc::Sender<(usize, f64)>,
) -> Result<Srnpb> {
    let mut trainer = Trainer::new(data, config)?;
    let mut reported = 0;
    for epoch in 1..=config.epochs {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let loss = trainer.epoch()?;
        if epoch % every == 0 || epoch == config.epochs {
            // The receiver outlives every sender (the scope joins them first).
            let _ = progress.send((epoch - reported, loss));
            reported = epoch;
        }
    }
    Ok(trainer.network())
}
