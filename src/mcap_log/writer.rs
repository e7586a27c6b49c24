//! [`EpisodeWriter`]: the domain messages of an episode (road, plan,
//! steps, contours, events) and the file they are written to.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use foxglove::messages::{Log, PointCloud, SceneUpdate, Timestamp};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions};

use super::cdr;
use super::channels::{Channels, Kind, Topic};
use super::chunks::Chunks;
use super::pointcloud::{Cloud, Layout};
use super::scene;
use super::topics;
use super::{EpisodeMeta, Footprint, Level, McapLogError, RoadGeometry};
use crate::scenario::Delta;

/// Largest spacing of the points along vehicle outlines \[m\]: a 5 m × 2 m
/// car is drawn with 6 points (its corners and the middle of its long
/// edges). The outlines are for viewers that draw point clouds only (Rerun
/// opening the raw file); Foxglove draws the `/scene/vehicles` cubes. The
/// time to write a log is mostly compressing its bytes.
pub const OUTLINE_SPACING: f64 = 2.5;
/// Largest spacing of the samples along the plan \[m\].
const PLAN_SPACING: f64 = 1.0;
/// Points along one drawn lane boundary (4 m apart on a 400 m road: a
/// line at the road's scale; the `/scene/road` lines are exact).
const ROAD_POINTS: usize = 100;

const EGO_RGBA: [u8; 4] = [0, 120, 255, 255];
/// The surrounding vehicles' colours, in the order they are first logged
/// (then again from the first): a vehicle's outline, cube, expected path and
/// contour share its colour, and `deltalane replay` reads it from the log.
pub const VEHICLE_PALETTE: [[u8; 4]; 6] = [
    [255, 127, 14, 255],
    [214, 39, 40, 255],
    [148, 103, 189, 255],
    [140, 86, 75, 255],
    [227, 119, 194, 255],
    [188, 189, 34, 255],
];
const PLAN_RGBA: [u8; 4] = [40, 200, 80, 255];
/// Alpha of expected paths and contours (drawn in their vehicle's colour).
const PATH_ALPHA: u8 = 200;
const CONTOUR_ALPHA: u8 = 160;
const ROAD_RGBA: [u8; 4] = [200, 200, 200, 255];

/// Writes one episode to one MCAP file (zstd chunks, standard schemas; see
/// the [module docs](super) for the channels).
///
/// Times `t` are simulation seconds (finite, ≥ 0); the log time and the
/// stamp of each message are [`EpisodeMeta::time_origin_ns`] plus `t` in
/// nanoseconds. [`EpisodeWriter::finish`] writes the
/// summary and index; dropping an unfinished writer finishes it too
/// (ignoring errors), so only a killed process leaves a truncated file.
pub struct EpisodeWriter {
    path: PathBuf,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    channels: Channels,
    sequence: u32,
    delta: f64,
    /// Each obstacle's Δ_j, logged at every step when some differ from Δ.
    obstacle_delta: Vec<(String, f64)>,
    time_origin_ns: u64,
    /// Each surrounding vehicle's colour, by name, in the order first logged.
    colors: HashMap<String, [u8; 4]>,
    buf: Vec<u8>,
    chunks: Chunks,
    /// The encoded layouts of clouds without extra fields, float64 (footprints, road, paths) and
    /// float32 (contours).
    plain_cloud: Layout,
    single_cloud: Layout,
    /// The vehicles' cubes of the last step, updated in place at every step.
    scene: SceneUpdate,
}

impl EpisodeWriter {
    /// Creates (or replaces) the file at `path`, creating its folder, and
    /// writes the metadata record `episode` and the `/episode/meta` message.
    pub fn create(path: impl AsRef<Path>, meta: &EpisodeMeta) -> Result<Self, McapLogError> {
        let path = path.as_ref().to_path_buf();
        let io = |what, source| McapLogError::Io {
            path: path.clone(),
            what,
            source,
        };
        if let Err(e) = Delta::new(meta.delta) {
            return Err(McapLogError::Invalid {
                path,
                what: "create",
                problem: e.to_string(),
            });
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| io("creating the folder", e))?;
        }
        let file = File::create(&path).map_err(|e| io("creating the file", e))?;
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .chunk_size(None)
            .library(concat!("deltalane ", env!("CARGO_PKG_VERSION")));
        let mcap = options
            .create(BufWriter::with_capacity(64 * 1024, file))
            .map_err(|e| McapLogError::Mcap {
                path: path.clone(),
                what: "starting the MCAP file",
                source: e,
            })?;
        let mut w = EpisodeWriter {
            path,
            mcap: Some(mcap),
            channels: Channels::default(),
            sequence: 0,
            delta: meta.delta,
            obstacle_delta: meta.obstacle_deltas().unwrap_or_default().to_vec(),
            time_origin_ns: meta.time_origin_ns,
            colors: HashMap::new(),
            buf: Vec::with_capacity(4096),
            chunks: Chunks::default(),
            plain_cloud: Layout::of(&Cloud {
                points: &[],
                rgba: [0; 4],
                extra: &[],
                single: false,
            }),
            single_cloud: Layout::of(&Cloud {
                points: &[],
                rgba: [0; 4],
                extra: &[],
                single: true,
            }),
            scene: SceneUpdate::default(),
        };
        let record = Metadata {
            name: "episode".into(),
            metadata: meta.to_metadata(),
        };
        let (mcap, path) = w.parts("create")?;
        mcap.write_metadata(&record)
            .map_err(|e| McapLogError::Mcap {
                path: path.to_path_buf(),
                what: "create: writing the metadata record",
                source: e,
            })?;
        let mut cdr = Vec::new();
        meta.to_cdr(&mut cdr);
        let origin = w.time_origin_ns;
        w.write(
            Topic::Fixed(topics::META),
            Kind::Meta,
            origin,
            &cdr,
            "create",
        )?;
        Ok(w)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether [`EpisodeWriter::finish`] has run.
    pub fn is_finished(&self) -> bool {
        self.mcap.is_none()
    }

    /// Logs the road's lane boundaries on `/world/road` at `t = 0`.
    pub fn log_road(&mut self, road: &RoadGeometry) -> Result<(), McapLogError> {
        const WHAT: &str = "log_road";
        let ok = road.lanes > 0
            && road.lane_width.is_finite()
            && road.lane_width > 0.0
            && road.x_min.is_finite()
            && road.x_max.is_finite()
            && road.x_min < road.x_max;
        if !ok {
            return Err(self.invalid(
                WHAT,
                format!("{road:?} needs lanes ≥ 1, lane_width > 0 and finite x_min < x_max"),
            ));
        }
        let n = ROAD_POINTS;
        let dx = (road.x_max - road.x_min) / (n - 1) as f64;
        let points: Vec<[f64; 2]> = road
            .boundaries()
            .into_iter()
            .flat_map(|y| (0..n).map(move |i| [road.x_min + dx * i as f64, y]))
            .collect();
        let cloud = Cloud {
            points: &points,
            rgba: ROAD_RGBA,
            extra: &[],
            single: false,
        };
        self.write_cloud(Topic::Fixed(topics::ROAD), 0.0, &cloud, WHAT)?;
        let lines: Vec<Vec<[f64; 2]>> = road
            .boundaries()
            .into_iter()
            .map(|y| vec![[road.x_min, y], [road.x_max, y]])
            .collect();
        let (ns, stamp) = self.stamp(0.0, WHAT)?;
        let update = scene::lines(stamp, "lane lines", &lines, ROAD_RGBA, 0.15, false);
        self.write_message(
            Topic::Fixed(topics::SCENE_ROAD),
            Kind::Scene,
            ns,
            &update,
            WHAT,
        )
    }

    /// Logs the planned trajectory made at time `t`: `waypoints[i]` is the
    /// position at `times[i]`. It is written as samples along the pieces
    /// (at most 1 m apart) with the fields `t` (time of the
    /// sample) and `knot` (1 at a waypoint, 0 between).
    pub fn log_plan(
        &mut self,
        t: f64,
        waypoints: &[[f64; 2]],
        times: &[f64],
    ) -> Result<(), McapLogError> {
        const WHAT: &str = "log_plan";
        if waypoints.is_empty() || waypoints.len() != times.len() {
            return Err(self.invalid(
                WHAT,
                format!(
                    "{} waypoints and {} times: need as many times as waypoints, at least one",
                    waypoints.len(),
                    times.len()
                ),
            ));
        }
        if !all_finite(waypoints.iter().flatten()) || !all_finite(times) {
            return Err(self.invalid(WHAT, "waypoints and times must be finite".into()));
        }
        if times.windows(2).any(|w| w[1] < w[0]) {
            return Err(self.invalid(WHAT, "times must not decrease".into()));
        }
        let (mut points, mut ts, mut knots) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..waypoints.len() {
            points.push(waypoints[i]);
            ts.push(times[i]);
            knots.push(1.0);
            if let (Some(b), Some(tb)) = (waypoints.get(i + 1), times.get(i + 1)) {
                let a = waypoints[i];
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                let n = (len / PLAN_SPACING).ceil().clamp(1.0, 200.0) as usize;
                for j in 1..n {
                    let s = j as f64 / n as f64;
                    points.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
                    ts.push(times[i] + s * (tb - times[i]));
                    knots.push(0.0);
                }
            }
        }
        let extra: [(&str, &[f64]); 2] = [("t", &ts), ("knot", &knots)];
        let cloud = Cloud {
            points: &points,
            rgba: PLAN_RGBA,
            extra: &extra,
            single: false,
        };
        self.write_cloud(Topic::Fixed(topics::PLAN), t, &cloud, WHAT)?;
        let (ns, stamp) = self.stamp(t, WHAT)?;
        let update = scene::lines(stamp, "plan", &[waypoints.to_vec()], PLAN_RGBA, 0.3, false);
        self.write_message(
            Topic::Fixed(topics::SCENE_PLAN),
            Kind::Scene,
            ns,
            &update,
            WHAT,
        )?;
        let poses = scene::waypoint_poses(stamp, waypoints);
        self.write_message(
            Topic::Fixed(topics::PLAN_POSES),
            Kind::Poses,
            ns,
            &poses,
            WHAT,
        )
    }

    /// Logs the expected centre path of each obstacle on
    /// `/world/expected_paths/<name>` at `t = 0`.
    pub fn log_expected_paths<S, P>(&mut self, paths: &[(S, P)]) -> Result<(), McapLogError>
    where
        S: AsRef<str>,
        P: AsRef<[[f64; 2]]>,
    {
        const WHAT: &str = "log_expected_paths";
        for (name, points) in paths {
            let (name, points) = (name.as_ref(), points.as_ref());
            if !all_finite(points.iter().flatten()) {
                return Err(self.invalid(WHAT, format!("the path of {name:?} is not finite")));
            }
            let rgba = self.color_of(name, PATH_ALPHA);
            let cloud = Cloud {
                points,
                rgba,
                extra: &[],
                single: false,
            };
            self.write_cloud(
                Topic::Child(topics::EXPECTED_PATHS, name),
                0.0,
                &cloud,
                WHAT,
            )?;
        }
        Ok(())
    }

    /// Logs one simulation step at time `t`: the outlines of the ego and of
    /// every vehicle ([`Footprint::outline`]: the first point is the
    /// front-left corner, the second lies behind it on the left edge, so a
    /// reader recovers the footprint exactly), and per obstacle `i` its risk
    /// bound and footprint clearance (NaN for "not available"), named after
    /// `vehicles[i]` (`obstacle<i>` past the end of `vehicles`), and Δ
    /// (and each obstacle's Δ_j when the metadata's differ from Δ).
    ///
    /// A step starts a new chunk once the current one holds
    /// about 64 KiB, so chunks hold whole steps.
    pub fn log_step<S: AsRef<str>>(
        &mut self,
        t: f64,
        ego: Footprint,
        vehicles: &[(S, Footprint)],
        risk_bounds: &[f64],
        clearances: &[f64],
    ) -> Result<(), McapLogError> {
        const WHAT: &str = "log_step";
        if self.chunks.step_should_close() {
            self.end_chunk(WHAT)?;
        }
        if !ego.is_valid() {
            return Err(self.invalid(WHAT, format!("ego footprint {ego:?} is not finite")));
        }
        if let Some((name, f)) = vehicles.iter().find(|(_, f)| !f.is_valid()) {
            return Err(self.invalid(
                WHAT,
                format!("footprint of {:?} {f:?} is not finite", name.as_ref()),
            ));
        }
        let outline = ego.outline(OUTLINE_SPACING);
        let cloud = Cloud {
            points: &outline,
            rgba: EGO_RGBA,
            extra: &[],
            single: false,
        };
        self.write_cloud(Topic::Fixed(topics::EGO), t, &cloud, WHAT)?;
        for (name, f) in vehicles {
            let outline = f.outline(OUTLINE_SPACING);
            let cloud = Cloud {
                points: &outline,
                rgba: self.color_of(name.as_ref(), 255),
                extra: &[],
                single: false,
            };
            self.write_cloud(
                Topic::Child(topics::VEHICLES, name.as_ref()),
                t,
                &cloud,
                WHAT,
            )?;
        }
        let (ns, stamp) = self.stamp(t, WHAT)?;
        let mut update = std::mem::take(&mut self.scene);
        let cubes = std::iter::once(("ego", ego, EGO_RGBA)).chain(
            vehicles
                .iter()
                .map(|(n, f)| (n.as_ref(), *f, self.color_of(n.as_ref(), 255))),
        );
        scene::set_vehicles(&mut update, stamp, cubes);
        let written = self.write_message(
            Topic::Fixed(topics::SCENE_VEHICLES),
            Kind::Scene,
            ns,
            &update,
            WHAT,
        );
        self.scene = update;
        written?;
        let tf = scene::ego_transform(stamp, ego);
        self.write_message(Topic::Fixed(topics::TF), Kind::Transform, ns, &tf, WHAT)?;
        let name = |i: usize| {
            vehicles
                .get(i)
                .map(|(n, _)| std::borrow::Cow::Borrowed(n.as_ref()))
                .unwrap_or_else(|| format!("obstacle{i}").into())
        };
        for (i, &r) in risk_bounds.iter().enumerate() {
            self.write_scalar(Topic::Child(topics::RISK_BOUND, &name(i)), t, r, WHAT)?;
        }
        for (i, &c) in clearances.iter().enumerate() {
            self.write_scalar(Topic::Child(topics::CLEARANCE, &name(i)), t, c, WHAT)?;
        }
        self.write_scalar(Topic::Fixed(topics::DELTA), t, self.delta, WHAT)?;
        let own = std::mem::take(&mut self.obstacle_delta);
        let written = own.iter().try_for_each(|(name, d)| {
            self.write_scalar(Topic::Child(topics::DELTA, name), t, *d, WHAT)
        });
        self.obstacle_delta = own;
        written
    }

    /// Logs samples of the Δ-contour of `obstacle` at time `t` on
    /// `/world/contours/<obstacle>` (`x`, `y` as float32: a drawing).
    pub fn log_contour(
        &mut self,
        t: f64,
        obstacle: &str,
        points: &[[f64; 2]],
    ) -> Result<(), McapLogError> {
        const WHAT: &str = "log_contour";
        if !all_finite(points.iter().flatten()) {
            return Err(self.invalid(WHAT, format!("contour of {obstacle:?} is not finite")));
        }
        let rgba = self.color_of(obstacle, CONTOUR_ALPHA);
        let cloud = Cloud {
            points,
            rgba,
            extra: &[],
            single: true,
        };
        self.write_cloud(Topic::Child(topics::CONTOURS, obstacle), t, &cloud, WHAT)?;
        if points.len() < 2 {
            return Ok(());
        }
        let (ns, stamp) = self.stamp(t, WHAT)?;
        let id = format!("contour {obstacle}");
        let update = scene::lines(stamp, &id, &[points.to_vec()], rgba, 0.1, true);
        self.write_message(
            Topic::Fixed(topics::SCENE_CONTOURS),
            Kind::Scene,
            ns,
            &update,
            WHAT,
        )
    }

    /// Logs an event (plan result, collision, fallback …) on `/events`.
    pub fn log_event(&mut self, t: f64, level: Level, text: &str) -> Result<(), McapLogError> {
        const WHAT: &str = "log_event";
        let (ns, stamp) = self.stamp(t, WHAT)?;
        let msg = Log {
            timestamp: Some(stamp),
            level: level.foxglove() as i32,
            message: text.to_string(),
            name: "deltalane".into(),
            file: String::new(),
            line: 0,
        };
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        msg.encode(&mut buf).expect("a Vec grows as needed");
        let r = self.write(Topic::Fixed(topics::EVENTS), Kind::Log, ns, &buf, WHAT);
        self.buf = buf;
        r
    }

    /// Writes the last chunk, the summary (schemas, channels, statistics,
    /// indexes) and the footer, and closes the file. Later calls do nothing.
    pub fn finish(&mut self) -> Result<(), McapLogError> {
        let Some(mut mcap) = self.mcap.take() else {
            return Ok(());
        };
        mcap.finish().map_err(|e| McapLogError::Mcap {
            path: self.path.clone(),
            what: "finish",
            source: e,
        })?;
        let file = mcap
            .into_inner()
            .into_inner()
            .map_err(|e| McapLogError::Io {
                path: self.path.clone(),
                what: "finish: flushing",
                source: e.into_error(),
            })?;
        drop(file);
        Ok(())
    }

    fn invalid(&self, what: &'static str, problem: String) -> McapLogError {
        McapLogError::Invalid {
            path: self.path.clone(),
            what,
            problem,
        }
    }

    fn parts(
        &mut self,
        what: &'static str,
    ) -> Result<(&mut mcap::Writer<BufWriter<File>>, &Path), McapLogError> {
        match self.mcap.as_mut() {
            Some(m) => Ok((m, &self.path)),
            None => Err(McapLogError::Finished {
                path: self.path.clone(),
                what,
            }),
        }
    }

    fn finished(&self, what: &'static str) -> McapLogError {
        McapLogError::Finished {
            path: self.path.clone(),
            what,
        }
    }

    /// The colour of the surrounding vehicle `name` (the next of
    /// [`VEHICLE_PALETTE`] when it is new) with alpha `alpha`.
    fn color_of(&mut self, name: &str, alpha: u8) -> [u8; 4] {
        let rgba = match self.colors.get(name) {
            Some(&c) => c,
            None => {
                let c = VEHICLE_PALETTE[self.colors.len() % VEHICLE_PALETTE.len()];
                self.colors.insert(name.to_string(), c);
                c
            }
        };
        [rgba[0], rgba[1], rgba[2], alpha]
    }

    /// Log time \[ns\] and message timestamp of simulation time `t`
    /// (after the time origin).
    fn stamp(&self, t: f64, what: &'static str) -> Result<(u64, Timestamp), McapLogError> {
        let end = u32::MAX as f64 - self.time_origin_ns as f64 * 1e-9;
        if !(t >= 0.0 && t < end) {
            return Err(self.invalid(what, format!("time t = {t} must be finite and ≥ 0")));
        }
        let ns = self.time_origin_ns + (t * 1e9).round() as u64;
        let stamp = Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32);
        Ok((ns, stamp))
    }

    fn write_cloud(
        &mut self,
        topic: Topic,
        t: f64,
        cloud: &Cloud,
        what: &'static str,
    ) -> Result<(), McapLogError> {
        let (ns, stamp) = self.stamp(t, what)?;
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        if cloud.extra.is_empty() {
            let layout = if cloud.single {
                &self.single_cloud
            } else {
                &self.plain_cloud
            };
            cloud.encode_with(layout, stamp, &mut buf);
        } else {
            let msg: PointCloud = cloud.message(stamp);
            msg.encode(&mut buf).expect("a Vec grows as needed");
        }
        let r = self.write(topic, Kind::PointCloud, ns, &buf, what);
        self.buf = buf;
        r
    }

    /// Writes one protobuf message `msg` of `kind`.
    fn write_message<M: Encode>(
        &mut self,
        topic: Topic,
        kind: Kind,
        ns: u64,
        msg: &M,
        what: &'static str,
    ) -> Result<(), McapLogError> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        msg.encode(&mut buf).expect("a Vec grows as needed");
        let r = self.write(topic, kind, ns, &buf, what);
        self.buf = buf;
        r
    }

    fn write_scalar(
        &mut self,
        topic: Topic,
        t: f64,
        value: f64,
        what: &'static str,
    ) -> Result<(), McapLogError> {
        let (ns, _) = self.stamp(t, what)?;
        let mut buf = std::mem::take(&mut self.buf);
        cdr::float64_multi_array("value", &[value], &mut buf);
        let r = self.write(topic, Kind::Scalars, ns, &buf, what);
        self.buf = buf;
        r
    }

    /// Writes one message, adding its schema and channel on first use.
    fn write(
        &mut self,
        topic: Topic,
        kind: Kind,
        log_time: u64,
        data: &[u8],
        what: &'static str,
    ) -> Result<(), McapLogError> {
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(self.finished(what));
        };
        let channel_id = self.channels.id(mcap, &self.path, topic, kind, what)?;
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        mcap.write_to_known_channel(&header, data)
            .map_err(|e| McapLogError::Mcap {
                path: self.path.clone(),
                what,
                source: e,
            })?;
        if self.chunks.record(data.len()) {
            self.end_chunk(what)?;
        }
        Ok(())
    }

    /// Closes the current chunk and flushes it to the file.
    fn end_chunk(&mut self, what: &'static str) -> Result<(), McapLogError> {
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(self.finished(what));
        };
        self.chunks.close(mcap, &self.path, what)
    }
}

impl Drop for EpisodeWriter {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

fn all_finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> bool {
    values.into_iter().all(|v| v.is_finite())
}
