function r = cycles(files, varargin)
%OPENOFM.CYCLES  Gait cycles of processed walking trials, time-normalised.
%   r = openofm.cycles(files, 'Points', 101) as `ofm cycles`: files is one
%   processed C3D (an `ofm process` / `ofm dynamic` output with foot strikes
%   and foot offs in its EVENT group, e.g. from `ofm events -o`) or a cell
%   of them. Each cycle runs from a foot strike to the next foot strike of
%   the same side; every OFM angle and ArchHeightIndex is time-normalised
%   to Points points (0-100 %, linear interpolation in time, NaN next to an
%   invalid frame). r has:
%     points, percent (points x 1), version, trials, channels ('TIBA', ...)
%     cycles     struct array: trial, side ('Left'/'Right'), cycle,
%                foot_strike, next_foot_strike, foot_off (NaN when none),
%                foot_off_pct, stride_time (s), cadence (steps/min),
%                stance_pct, curves.HFTBA (points x 3), discrete.HFTBA.
%                at_foot_strike (1 x 3), ...
%     mean.Left.HFTBA, sd.Left.HFTBA (points x 3), n.Left.HFTBA (cycles)
%     excluded   struct array: trial, side, cycle, channel, reason
%   E.g. plot(r.percent, r.mean.Right.FFHFA(:, 1))
%   Errors: openofm:io, openofm:format, openofm:model, openofm:usage.
  r = ofm_mex('cycles', files, varargin{:});
end
