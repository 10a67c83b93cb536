function [ev, info] = events(file, varargin)
%OPENOFM.EVENTS  Gait events of a walking trial: foot strike and foot off.
%   [ev, info] = openofm.events(file, Name, Value, ...) as `ofm events`:
%   the trial's own events, plus detected foot strikes and foot offs for
%   each side that has none. Options:
%     'Method'   'auto' (default: force plates where a single foot is on a
%                plate, markers elsewhere), 'kinematic' (heel and toe
%                relative to the pelvis), 'force' (plates only) or 'zeni'
%                (Zeni et al. 2008 as published, for comparison)
%     'Replace'  true: drop the trial's foot strikes and foot offs first
%     'Settings' a settings.yml whose markers: map renames the trial's
%                labels first, as `ofm events --settings FILE`
%   ev has column fields context ('Left', 'Right', 'General'), label
%   ('Foot Strike', 'Foot Off', ...), description, time (s from the capture
%   start), frame (the file's frame numbers), icon_id, source ('file',
%   'kinematic', 'force'), sorted by time. info: ndetected, nkinematic,
%   nforce, nplates, note (what was used). E.g. the right foot strikes:
%     rfs = ev.frame(strcmp(ev.context, 'Right') & strcmp(ev.label, 'Foot Strike'));
%   Errors: openofm:io, openofm:format, openofm:model (no markers or plates
%   to detect with), openofm:usage.
  [ev, info] = ofm_mex('events', file, varargin{:});
end
