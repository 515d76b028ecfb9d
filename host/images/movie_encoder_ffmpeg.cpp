// movie_encoder_ffmpeg.cpp — 8-bit sRGB frames to an H.264 MP4 through FFmpeg's libraries: x264
// at a constant rate factor, yuv420p in BT.709 limited range, an odd width or height padded to
// even by repeating the last column or row (4:2:0 halves both), the index moved to the front
// (faststart) so a browser plays it while it downloads.
#include "images/movie_encoder_ffmpeg.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

namespace mflm {
namespace {

std::string av_error(int code) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {0};
    av_strerror(code, text, sizeof text);
    return text;
}

// The rate as a fraction: NTSC's 24000/1001, 30000/1001, 60000/1001 where fps is one of them to
// the float it passed through, else fps to a thousandth.
AVRational frame_rate(double fps) {
    const double ntsc = fps * 1.001;
    if (std::fabs(ntsc - std::round(ntsc)) < 1e-4 * ntsc && std::fabs(fps - std::round(fps)) > 1e-3)
        return AVRational{int(std::lround(ntsc)) * 1000, 1001};
    return av_d2q(std::round(fps * 1000.0) / 1000.0, 1000000);
}

struct Movie {
    AVFormatContext* format = nullptr;
    AVCodecContext* encoder = nullptr;
    AVStream* stream = nullptr;
    SwsContext* convert = nullptr;
    AVFrame* frame = nullptr;
    AVPacket* packet = nullptr;
    int width = 0, height = 0;         // the frames given
    int even_width = 0, even_height = 0;  // the frames encoded
    std::int64_t next_pts = 0;
    std::vector<std::uint8_t> padded;  // a frame padded to the even size

    ~Movie() {
        if (format && format->pb) avio_closep(&format->pb);
        avformat_free_context(format);
        avcodec_free_context(&encoder);
        sws_freeContext(convert);
        av_frame_free(&frame);
        av_packet_free(&packet);
    }
};

// Sends `f` (null: the end) and writes every packet the encoder gives back.
bool encode(Movie& m, const AVFrame* f, std::string* why) {
    int rc = avcodec_send_frame(m.encoder, f);
    if (rc < 0) {
        *why = "the encoder refused a frame (" + av_error(rc) + ")";
        return false;
    }
    for (;;) {
        rc = avcodec_receive_packet(m.encoder, m.packet);
        if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return true;
        if (rc < 0) {
            *why = "encoding failed (" + av_error(rc) + ")";
            return false;
        }
        av_packet_rescale_ts(m.packet, m.encoder->time_base, m.stream->time_base);
        m.packet->stream_index = m.stream->index;
        rc = av_interleaved_write_frame(m.format, m.packet);
        if (rc < 0) {
            *why = "writing the movie failed (" + av_error(rc) + ")";
            return false;
        }
    }
}

bool open_encoder(Movie& m, double fps, int crf, std::string* why) {
    // x264 alone: other H.264 encoders (hardware ones) take no constant rate factor
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) {
        *why = "this FFmpeg has no libx264 encoder (Debian's libavcodec has it)";
        return false;
    }
    m.stream = avformat_new_stream(m.format, nullptr);
    m.encoder = avcodec_alloc_context3(codec);
    m.packet = av_packet_alloc();
    m.frame = av_frame_alloc();
    if (!m.stream || !m.encoder || !m.packet || !m.frame) {
        *why = "out of memory";
        return false;
    }
    const AVRational rate = frame_rate(fps);
    m.encoder->width = m.even_width;
    m.encoder->height = m.even_height;
    m.encoder->pix_fmt = AV_PIX_FMT_YUV420P;
    m.encoder->framerate = rate;
    m.encoder->time_base = av_inv_q(rate);
    m.encoder->color_range = AVCOL_RANGE_MPEG;
    m.encoder->colorspace = AVCOL_SPC_BT709;
    m.encoder->color_primaries = AVCOL_PRI_BT709;
    m.encoder->color_trc = AVCOL_TRC_IEC61966_2_1;  // the frames are sRGB-encoded
    if (m.format->oformat->flags & AVFMT_GLOBALHEADER) m.encoder->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    av_opt_set_int(m.encoder->priv_data, "crf", crf, 0);
    av_opt_set(m.encoder->priv_data, "preset", "medium", 0);
    int rc = avcodec_open2(m.encoder, codec, nullptr);
    if (rc < 0) {
        *why = std::string("cannot open the ") + codec->name + " encoder (" + av_error(rc) + ")";
        return false;
    }
    m.stream->time_base = m.encoder->time_base;
    m.stream->avg_frame_rate = rate;
    rc = avcodec_parameters_from_context(m.stream->codecpar, m.encoder);
    if (rc < 0) {
        *why = "cannot describe the stream (" + av_error(rc) + ")";
        return false;
    }
    m.frame->format = m.encoder->pix_fmt;
    m.frame->width = m.even_width;
    m.frame->height = m.even_height;
    rc = av_frame_get_buffer(m.frame, 0);
    if (rc < 0) {
        *why = "cannot allocate a frame (" + av_error(rc) + ")";
        return false;
    }
    m.convert = sws_getContext(m.even_width, m.even_height, AV_PIX_FMT_RGB24, m.even_width, m.even_height,
                               AV_PIX_FMT_YUV420P, SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
    if (!m.convert) {
        *why = "cannot make the colour conversion";
        return false;
    }
    // full-range RGB in, limited-range BT.709 YUV out (swscale defaults to BT.601)
    const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
    sws_setColorspaceDetails(m.convert, bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);
    return true;
}

}  // namespace

void* movie_open(const char* path, int width, int height, double fps, int crf, std::string* why) try {
    if (width <= 0 || height <= 0 || !(fps > 0.0)) {
        *why = "a movie needs a frame size and a frame rate";
        return nullptr;
    }
    av_log_set_level(AV_LOG_ERROR);  // x264's statistics are not the user's business
    auto m = std::make_unique<Movie>();
    m->width = width;
    m->height = height;
    m->even_width = width + (width & 1);
    m->even_height = height + (height & 1);
    const std::string file = std::string("file:") + path;  // a path with a colon is no protocol
    int rc = avformat_alloc_output_context2(&m->format, nullptr, "mp4", file.c_str());
    if (rc < 0 || !m->format) {
        *why = "no MP4 muxer (" + av_error(rc) + ")";
        return nullptr;
    }
    if (!open_encoder(*m, fps, crf, why)) return nullptr;
    rc = avio_open(&m->format->pb, file.c_str(), AVIO_FLAG_WRITE);
    if (rc < 0) {
        *why = av_error(rc);
        return nullptr;
    }
    AVDictionary* options = nullptr;
    av_dict_set(&options, "movflags", "+faststart", 0);
    rc = avformat_write_header(m->format, &options);
    av_dict_free(&options);
    if (rc < 0) {
        *why = "cannot write the movie's header (" + av_error(rc) + ")";
        return nullptr;
    }
    return m.release();
} catch (const std::exception& e) {
    *why = e.what();
    return nullptr;
}

bool movie_frame(void* movie, const std::uint8_t* rgb, std::string* why) try {
    Movie& m = *static_cast<Movie*>(movie);
    const std::uint8_t* source = rgb;
    if (m.even_width != m.width || m.even_height != m.height) {
        const std::size_t row = std::size_t(m.width) * 3, even_row = std::size_t(m.even_width) * 3;
        m.padded.resize(even_row * std::size_t(m.even_height));
        for (int y = 0; y < m.even_height; ++y) {
            const std::uint8_t* from = rgb + std::size_t(std::min(y, m.height - 1)) * row;
            std::uint8_t* to = m.padded.data() + std::size_t(y) * even_row;
            std::memcpy(to, from, row);
            if (m.even_width != m.width) std::memcpy(to + row, from + row - 3, 3);
        }
        source = m.padded.data();
    }
    int rc = av_frame_make_writable(m.frame);
    if (rc < 0) {
        *why = av_error(rc);
        return false;
    }
    const std::uint8_t* planes[4] = {source, nullptr, nullptr, nullptr};  // swscale reads four
    const int strides[4] = {3 * m.even_width, 0, 0, 0};
    if (sws_scale(m.convert, planes, strides, 0, m.even_height, m.frame->data, m.frame->linesize) != m.even_height) {
        *why = "the colour conversion failed";
        return false;
    }
    m.frame->pts = m.next_pts++;
    return encode(m, m.frame, why);
} catch (const std::exception& e) {
    *why = e.what();
    return false;
}

bool movie_close(void* movie, bool finish, std::string* why) try {
    std::unique_ptr<Movie> m(static_cast<Movie*>(movie));
    if (!finish) return true;
    if (!encode(*m, nullptr, why)) return false;
    const int rc = av_write_trailer(m->format);
    if (rc < 0) {
        *why = "cannot finish the movie (" + av_error(rc) + ")";
        return false;
    }
    const int closed = avio_closep(&m->format->pb);
    if (closed < 0) {
        *why = "cannot close the movie (" + av_error(closed) + ")";
        return false;
    }
    return true;
} catch (const std::exception& e) {
    *why = e.what();
    return false;
}

}  // namespace mflm
