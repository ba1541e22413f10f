//! Segment and view commands on the emulator, and RENEW VIEW: erase a view and redraw the
//! visible retained segments through it in priority order (the conventions are in
//! [`super::segments`] and [`super::views`]).

use super::execute::Done;
use super::segments::{Target, finite};
use super::views::View;
use super::{Emulator, EmulatorError};
use crate::Command;

impl Emulator {
    /// BEGIN/END SEGMENT, the segment attributes, DELETE, RENAME, SET PIVOT POINT, RENEW VIEW.
    pub(super) fn segment_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
            C::BeginSegment(n) => {
                if *n <= 0 {
                    return self.not_modelled(kind, format!("segment {n}: numbers are > 0"));
                }
                if let Some(open) = self.segments.open {
                    self.not_modelled(kind, format!("segment {open} still open, closed"))?;
                }
                if self.segments.begin(*n, self.draw_state()) {
                    self.not_modelled(kind, format!("segment {n} existed and is replaced"))?;
                }
            }
            C::EndSegment => {
                let closed = self.segments.open.take();
                if closed.is_none() {
                    self.not_modelled(kind, "END SEGMENT without an open segment".into())?;
                }
            }
            C::SetPivotPoint(p) => self.segments.pivot = *p,
            C::SetSegmentPosition { segment, position } => {
                let p = *position;
                self.update_segments(kind, *segment, |l| l.position = Some(p))?;
            }
            C::SetSegmentImageTransform {
                segment,
                x_scale,
                y_scale,
                rotation,
                position,
            } => {
                let (Some(sx), Some(sy), Some(r)) =
                    (finite(*x_scale), finite(*y_scale), finite(*rotation))
                else {
                    return self.not_modelled(kind, "a scale or rotation is not finite".into());
                };
                let p = *position;
                self.update_segments(kind, *segment, |l| {
                    l.x_scale = sx;
                    l.y_scale = sy;
                    l.rotation_degrees = r;
                    l.position = Some(p);
                })?;
            }
            C::SetSegmentVisibility { segment, visible } => {
                let v = *visible != 0;
                self.update_segments(kind, *segment, |l| l.visible = v)?;
            }
            C::SetSegmentHighlighting {
                segment,
                highlighted,
            } => {
                let h = *highlighted != 0;
                self.update_segments(kind, *segment, |l| l.highlighted = h)?;
            }
            C::SetSegmentPriority { segment, priority } => {
                let p = *priority;
                self.update_segments(kind, *segment, |l| l.priority = p)?;
            }
            // pick input and writing modes do not change what a still screen shows
            C::SetSegmentDetectability { .. } | C::SetSegmentWritingMode { .. } => {}
            C::RenameSegment { old, new } => {
                let renamed = self.segments.rename(*old, *new);
                if !renamed {
                    self.not_modelled(kind, format!("no segment {old}"))?;
                }
            }
            C::DeleteSegment(n) => {
                self.segments.delete(*n);
            }
            C::RenewView(n) => self.renew_views(*n),
            _ => {}
        }
        Ok(())
    }

    /// Apply `f` to the segments segment number `n` names; a missing segment is reported.
    fn update_segments(
        &mut self,
        kind: &str,
        n: i16,
        f: impl Fn(&mut super::segments::SegmentLook),
    ) -> Result<(), EmulatorError> {
        if self.segments.update(Target::of(n), f) == 0 && Target::of(n) != Target::All {
            self.not_modelled(kind, format!("no segment {n}"))?;
        }
        Ok(())
    }

    /// SELECT VIEW, SET VIEWPORT, SET VIEW ATTRIBUTES.
    pub(super) fn view_command(&mut self, kind: &str, command: &Command) -> Done {
        match command {
            Command::SelectView(n) => {
                self.views.current_mut().window = self.window;
                self.views.select(*n);
                self.window = self.views.current().window;
            }
            Command::SetViewport {
                lower_left,
                upper_right,
            } => {
                if lower_left.x == upper_right.x || lower_left.y == upper_right.y {
                    self.not_modelled(
                        kind,
                        format!("empty viewport {lower_left:?}–{upper_right:?}"),
                    )?;
                }
                let v = self.views.current_mut();
                v.viewport_lower_left = *lower_left;
                v.viewport_upper_right = *upper_right;
            }
            Command::SetViewAttributes { wipe_index, .. } => {
                let wipe = self.index_param(kind, *wipe_index)?;
                self.views.current_mut().wipe_index = wipe;
            }
            _ => {}
        }
        self.fb.set_clip(self.current_view().clip());
        Ok(())
    }

    /// RENEW VIEW `n`: −1 every view, 0 the current one, else view `n` [INF for 0].
    fn renew_views(&mut self, n: i16) {
        self.views.current_mut().window = self.window;
        let numbers: Vec<i16> = match n {
            -1 => self.views.views.keys().copied().collect(),
            0 => vec![self.views.current],
            n if self.views.views.contains_key(&n) => vec![n],
            _ => Vec::new(),
        };
        for v in numbers {
            let view = self.views.views[&v];
            self.renew(view);
        }
    }

    /// Erase `view`'s viewport to its wipe index and redraw the visible segments through it.
    fn renew(&mut self, view: View) {
        let clip = view.clip();
        if view.is_full_screen() && view.wipe_index == 0 {
            self.erase();
        } else {
            for y in clip.bottom..=clip.top {
                self.fb.fill_span(clip.left, clip.right, y, view.wipe_index);
            }
        }
        let saved_clip = self.fb.clip();
        let saved_state = self.draw_state();
        let saved_panel = self.panel.take();
        let saved_offset = self.offset;
        self.fb.set_clip(clip);
        self.render_view = Some(view);
        self.replaying = true;
        let segments: Vec<_> = self
            .segments
            .drawing_order()
            .into_iter()
            .map(|s| (s.start.clone(), s.transform(), s.commands.clone()))
            .collect();
        for (start, transform, commands) in segments {
            self.set_draw_state(&start);
            self.transform = Some(transform);
            for c in &commands {
                let _ = self.dispatch(super::command_kind(c), c);
            }
            self.panel = None;
        }
        self.transform = None;
        self.replaying = false;
        self.render_view = None;
        self.set_draw_state(&saved_state);
        self.panel = saved_panel;
        self.offset = saved_offset;
        self.fb.set_clip(saved_clip);
    }
}
